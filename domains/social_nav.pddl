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
;;
;; Two rules a plan keeps, whatever the timing of the person's requests:
;; * One navigation at a time per robot. Every action that drives the robot (approach,
;;   move_away, get_close, return) takes `(navigating ?r)` at start and gives it back at
;;   end, and may only start while it is free. The navigation skill, like Nav2's, has one
;;   goal at a time (a new goal preempts the running one), so two overlapping actions of
;;   one robot would make the first one fail. A negative condition, so a problem needs no
;;   "robot free" fact in its :init to be plannable.
;; * Requests are answered in the order they were made. When a request ?q comes while an
;;   earlier ?o is still waiting (its pending fact holds), the dialog bridge adds
;;   `(ahead ?o ?q)`; ?q's answer may only start when no request is ahead of it, and
;;   starting ?o's answer clears every `(ahead ?o _)`. A request made while another one is
;;   being answered waits for the robot to be free (rule one), so it comes after it too.
(define (domain social_nav)
  (:requirements :strips :typing :negative-preconditions :universal-preconditions
                 :conditional-effects :durative-actions)
  (:types
    robot person waypoint request - object)
  (:predicates
    (robot_at ?r - robot ?w - waypoint)
    (attending ?r - robot ?p - person)
    (approached ?r - robot ?p - person)
    (pending_move_away ?p - person ?q - request)
    (pending_get_close ?p - person ?q - request)
    (answered ?q - request)
    (navigating ?r - robot)
    (ahead ?o - request ?q - request))

  ;; Go from a waypoint to the person's interaction pose.
  (:durative-action approach
    :parameters (?r - robot ?from - waypoint ?p - person)
    :duration (= ?duration 15)
    :condition (and (at start (robot_at ?r ?from))
                    (at start (not (navigating ?r))))
    :effect (and (at start (navigating ?r))
                 (at start (not (robot_at ?r ?from)))
                 (at end (attending ?r ?p))
                 (at end (approached ?r ?p))
                 (at end (not (navigating ?r)))))

  ;; Answer "move away": grow the person's intimate radius (+0.2 m) and re-position.
  (:durative-action move_away
    :parameters (?r - robot ?p - person ?q - request)
    :duration (= ?duration 4)
    :condition (and (at start (pending_move_away ?p ?q))
                    (at start (forall (?o - request) (not (ahead ?o ?q))))
                    (at start (not (navigating ?r)))
                    (over all (attending ?r ?p)))
    :effect (and (at start (navigating ?r))
                 (at start (not (pending_move_away ?p ?q)))
                 (forall (?n - request) (at start (not (ahead ?q ?n))))
                 (at end (answered ?q))
                 (at end (not (navigating ?r)))))

  ;; Answer "get close": shrink the person's intimate radius (-0.1 m) and re-position.
  (:durative-action get_close
    :parameters (?r - robot ?p - person ?q - request)
    :duration (= ?duration 4)
    :condition (and (at start (pending_get_close ?p ?q))
                    (at start (forall (?o - request) (not (ahead ?o ?q))))
                    (at start (not (navigating ?r)))
                    (over all (attending ?r ?p)))
    :effect (and (at start (navigating ?r))
                 (at start (not (pending_get_close ?p ?q)))
                 (forall (?n - request) (at start (not (ahead ?q ?n))))
                 (at end (answered ?q))
                 (at end (not (navigating ?r)))))

  ;; Leave the person and go back to a waypoint (e.g. home).
  (:durative-action return
    :parameters (?r - robot ?p - person ?to - waypoint)
    :duration (= ?duration 15)
    :condition (and (at start (attending ?r ?p))
                    (at start (not (navigating ?r))))
    :effect (and (at start (navigating ?r))
                 (at start (not (attending ?r ?p)))
                 (at end (robot_at ?r ?to))
                 (at end (not (navigating ?r)))))
)
