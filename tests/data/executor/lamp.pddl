; Instantaneous actions (PlanSys2 executor semantics): the precondition of switch_on is
; checked when it is dispatched and while its executor runs; its effect (lamp_on) lands
; when the executor has finished.
(define (domain lamp)
  (:requirements :strips :durative-actions)
  (:predicates (powered) (switch_ok) (lamp_on) (read))
  (:action switch_on
    :parameters ()
    :precondition (and (powered) (switch_ok))
    :effect (lamp_on))
  (:durative-action read_book
    :parameters ()
    :duration (= ?duration 3)
    :condition (over all (lamp_on))
    :effect (at end (read))))
