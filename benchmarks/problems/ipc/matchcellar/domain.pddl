; Match cellar (in the style of IPC 2011): electricians mend fuses in a dark cellar; a fuse
; can be mended only while a match burns (REQUIRED concurrency: mend-fuse inside
; light-match); each match burns once, each electrician mends one fuse at a time.
(define (domain matchcellar)
  (:requirements :typing :durative-actions)
  (:types match fuse electrician - object)
  (:predicates (handfree ?e - electrician) (unused ?m - match) (light ?m - match) (mended ?f - fuse))
  (:durative-action light-match
    :parameters (?m - match)
    :duration (= ?duration 5)
    :condition (at start (unused ?m))
    :effect (and (at start (not (unused ?m))) (at start (light ?m)) (at end (not (light ?m)))))
  (:durative-action mend-fuse
    :parameters (?e - electrician ?f - fuse ?m - match)
    :duration (= ?duration 2)
    :condition (and (at start (handfree ?e)) (over all (light ?m)))
    :effect (and (at start (not (handfree ?e))) (at end (mended ?f)) (at end (handfree ?e))))
)
