; Relay stations (IPC-style, written for plansys's benchmark set): a station relays its
; message only when a second pulse starts while its first pulse is still on, so one ground
; durative action must overlap itself. Planners in POPF's tradition (Kairos among them)
; never overlap an action with itself and find no plan; aries and tamer allow it.
(define (domain relay)
  (:requirements :strips :typing :durative-actions :conditional-effects)
  (:types station)
  (:predicates (on ?s - station) (relayed ?s - station))
  (:durative-action pulse
    :parameters (?s - station)
    :duration (= ?duration 4)
    :condition (and)
    :effect (and (at start (when (on ?s) (relayed ?s)))
                 (at start (on ?s))
                 (at end (not (on ?s))))))
