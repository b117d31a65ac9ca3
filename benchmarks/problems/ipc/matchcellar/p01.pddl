(define (problem matchcellar-2)
  (:domain matchcellar)
  (:objects
    match0 match1 match2 match3 - match
    fuse0 fuse1 fuse2 fuse3 - fuse
    electrician0 - electrician)
  (:init
    (unused match0)
    (unused match1)
    (unused match2)
    (unused match3)
    (handfree electrician0))
  (:goal (and
      (mended fuse0)
      (mended fuse1)
      (mended fuse2)
      (mended fuse3)))
  (:metric minimize (total-time)))
