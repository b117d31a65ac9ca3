;; Social navigation domain (scenario 1 and 2 of the study "Impact of decision-making
;; system in social navigation").
;;
;; Why the model looks like this:
;; * `attending` says the robot stands at a person's interaction pose (in front of the
;;   person, facing them). It holds over all of move_away / get_close, because those
;;   actions only re-position the robot inside the same interaction.
;; * A person's request is a `request` object with a `pending_move_away` or
;;   `pending_get_close` fact; the dialog bridge adds the fact and the goal
;;   `(answered ?q)`, so the planner (not a script) decides to run move_away/get_close.
;; * Durations are nominal estimates (3.5 m at 0.3 m/s plus turning); the real completion
;;   time comes from the navigation skill.
(define (domain social_nav)
  (:requirements :strips :typing :durative-actions)
  (:types
    robot person waypoint request - object)
  (:predicates
    (robot_at ?r - robot ?w - waypoint)
    (attending ?r - robot ?p - person)
    (approached ?r - robot ?p - person)
    (pending_move_away ?p - person ?q - request)
    (pending_get_close ?p - person ?q - request)
    (answered ?q - request))

  ;; Go from a waypoint to the person's interaction pose.
  (:durative-action approach
    :parameters (?r - robot ?from - waypoint ?p - person)
    :duration (= ?duration 15)
    :condition (and (at start (robot_at ?r ?from)))
    :effect (and (at start (not (robot_at ?r ?from)))
                 (at end (attending ?r ?p))
                 (at end (approached ?r ?p))))

  ;; Answer "move away": grow the person's intimate radius (+0.2 m) and re-position.
  (:durative-action move_away
    :parameters (?r - robot ?p - person ?q - request)
    :duration (= ?duration 4)
    :condition (and (at start (pending_move_away ?p ?q))
                    (over all (attending ?r ?p)))
    :effect (and (at start (not (pending_move_away ?p ?q)))
                 (at end (answered ?q))))

  ;; Answer "get close": shrink the person's intimate radius (-0.1 m) and re-position.
  (:durative-action get_close
    :parameters (?r - robot ?p - person ?q - request)
    :duration (= ?duration 4)
    :condition (and (at start (pending_get_close ?p ?q))
                    (over all (attending ?r ?p)))
    :effect (and (at start (not (pending_get_close ?p ?q)))
                 (at end (answered ?q))))

  ;; Leave the person and go back to a waypoint (e.g. home).
  (:durative-action return
    :parameters (?r - robot ?p - person ?to - waypoint)
    :duration (= ?duration 15)
    :condition (and (at start (attending ?r ?p)))
    :effect (and (at start (not (attending ?r ?p)))
                 (at end (robot_at ?r ?to))))
)
