; Parking, temporal (in the style of IPC 2011): cars stand at curbs, at most two per curb
; (one at the curb, one double-parked beside it); a car moves only when nothing is
; parked beside it. Rearrange the cars into the goal layout.
(define (domain parking)
  (:requirements :typing :durative-actions)
  (:types car curb - object)
  (:predicates (at-curb ?c - car) (at-curb-num ?c - car ?k - curb) (behind-car ?c ?front - car)
               (car-clear ?c - car) (curb-clear ?k - curb))
  (:durative-action move-curb-to-curb
    :parameters (?c - car ?from ?to - curb)
    :duration (= ?duration 2)
    :condition (and (at start (car-clear ?c)) (at start (curb-clear ?to)) (at start (at-curb-num ?c ?from)))
    :effect (and (at start (not (curb-clear ?to))) (at start (not (at-curb-num ?c ?from)))
                 (at end (curb-clear ?from)) (at end (at-curb-num ?c ?to))))
  (:durative-action move-curb-to-car
    :parameters (?c - car ?from - curb ?to - car)
    :duration (= ?duration 2)
    :condition (and (at start (car-clear ?c)) (at start (car-clear ?to)) (at start (at-curb-num ?c ?from))
                    (at start (at-curb ?to)))
    :effect (and (at start (not (car-clear ?to))) (at start (not (at-curb-num ?c ?from)))
                 (at start (not (at-curb ?c))) (at end (curb-clear ?from)) (at end (behind-car ?c ?to))))
  (:durative-action move-car-to-curb
    :parameters (?c - car ?from - car ?to - curb)
    :duration (= ?duration 2)
    :condition (and (at start (car-clear ?c)) (at start (curb-clear ?to)) (at start (behind-car ?c ?from)))
    :effect (and (at start (not (curb-clear ?to))) (at start (not (behind-car ?c ?from)))
                 (at end (car-clear ?from)) (at end (at-curb-num ?c ?to)) (at end (at-curb ?c))))
  (:durative-action move-car-to-car
    :parameters (?c - car ?from ?to - car)
    :duration (= ?duration 2)
    :condition (and (at start (car-clear ?c)) (at start (car-clear ?to)) (at start (behind-car ?c ?from))
                    (at start (at-curb ?to)))
    :effect (and (at start (not (car-clear ?to))) (at start (not (behind-car ?c ?from)))
                 (at end (car-clear ?from)) (at end (behind-car ?c ?to))))
)
