; A type declared under two parents, as IPC storage does (area - object, area - surface):
; multiple inheritance, read as VAL and Kairos do. Here 'area' is also a 'place'.
(define (domain storage-mini)
  (:requirements :typing)
  (:types hoist crate - object
          surface place - object
          area - surface
          area - place)
  (:predicates (on ?c - crate ?s - surface) (hoist-at ?h - hoist ?p - place) (lifting ?h - hoist ?c - crate))
  (:action lift
    :parameters (?h - hoist ?c - crate ?a - area)
    :precondition (and (hoist-at ?h ?a) (on ?c ?a))
    :effect (and (not (on ?c ?a)) (lifting ?h ?c))))
