; Floor tile, temporal (in the style of IPC 2011): robots paint the tiles of a grid with
; their spray guns, the tile above or below the one they stand on; nobody can stand on a
; painted tile, so the order of painting matters (dead ends are easy to reach).
(define (domain floortile)
  (:requirements :typing :durative-actions)
  (:types robot tile color - object)
  (:predicates (robot-at ?r - robot ?t - tile) (up ?a ?b - tile) (down ?a ?b - tile)
               (right ?a ?b - tile) (left ?a ?b - tile) (clear ?t - tile) (painted ?t - tile ?c - color)
               (robot-has ?r - robot ?c - color) (available-color ?c - color))
  (:durative-action change-color
    :parameters (?r - robot ?c ?c2 - color)
    :duration (= ?duration 5)
    :condition (and (at start (robot-has ?r ?c)) (over all (available-color ?c2)))
    :effect (and (at start (not (robot-has ?r ?c))) (at end (robot-has ?r ?c2))))
  (:durative-action paint-up
    :parameters (?r - robot ?y ?x - tile ?c - color)
    :duration (= ?duration 2)
    :condition (and (over all (robot-has ?r ?c)) (over all (robot-at ?r ?x)) (over all (up ?y ?x))
                    (at start (clear ?y)))
    :effect (and (at start (not (clear ?y))) (at end (painted ?y ?c))))
  (:durative-action paint-down
    :parameters (?r - robot ?y ?x - tile ?c - color)
    :duration (= ?duration 2)
    :condition (and (over all (robot-has ?r ?c)) (over all (robot-at ?r ?x)) (over all (down ?y ?x))
                    (at start (clear ?y)))
    :effect (and (at start (not (clear ?y))) (at end (painted ?y ?c))))
  (:durative-action up
    :parameters (?r - robot ?x ?y - tile)
    :duration (= ?duration 3)
    :condition (and (at start (robot-at ?r ?x)) (at start (up ?y ?x)) (at start (clear ?y)))
    :effect (and (at start (not (robot-at ?r ?x))) (at end (robot-at ?r ?y))
                 (at start (not (clear ?y))) (at end (clear ?x))))
  (:durative-action down
    :parameters (?r - robot ?x ?y - tile)
    :duration (= ?duration 1)
    :condition (and (at start (robot-at ?r ?x)) (at start (down ?y ?x)) (at start (clear ?y)))
    :effect (and (at start (not (robot-at ?r ?x))) (at end (robot-at ?r ?y))
                 (at start (not (clear ?y))) (at end (clear ?x))))
  (:durative-action right
    :parameters (?r - robot ?x ?y - tile)
    :duration (= ?duration 1)
    :condition (and (at start (robot-at ?r ?x)) (at start (right ?y ?x)) (at start (clear ?y)))
    :effect (and (at start (not (robot-at ?r ?x))) (at end (robot-at ?r ?y))
                 (at start (not (clear ?y))) (at end (clear ?x))))
  (:durative-action left
    :parameters (?r - robot ?x ?y - tile)
    :duration (= ?duration 1)
    :condition (and (at start (robot-at ?r ?x)) (at start (left ?y ?x)) (at start (clear ?y)))
    :effect (and (at start (not (robot-at ?r ?x))) (at end (robot-at ?r ?y))
                 (at start (not (clear ?y))) (at end (clear ?x))))
)
