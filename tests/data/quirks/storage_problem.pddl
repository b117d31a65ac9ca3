(define (problem storage-mini-1) (:domain storage-mini)
  (:objects h1 - hoist c1 - crate a1 - area)
  (:init (hoist-at h1 a1) (on c1 a1))
  (:goal (and (lifting h1 c1))))
