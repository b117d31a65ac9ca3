; Every feature up_convert handles, in one small domain (not meant to be interesting).
(define (domain features)
  (:requirements :strips :typing :negative-preconditions :disjunctive-preconditions :equality
                 :quantified-preconditions :conditional-effects :fluents :durative-actions
                 :duration-inequalities :derived-predicates :timed-initial-literals)
  (:types vehicle place - object truck - vehicle bigtruck - truck)
  (:constants depot - place)
  (:predicates (at ?v - vehicle ?p - place) (road ?a ?b - place) (open ?p - place)
               (reachable ?v - vehicle ?p - place) (clean ?v - vehicle) (visited ?p - place))
  (:functions (fuel ?v - vehicle) (dist ?a ?b - place) (total))
  (:derived (reachable ?v - vehicle ?p - place) (exists (?q - place) (and (at ?v ?q) (road ?q ?p))))
  (:action wash
    :parameters (?t - truck)
    :precondition (and (not (clean ?t)) (imply (at ?t depot) (open depot))
                       (or (at ?t depot) (forall (?p - place) (not (visited ?p)))))
    :effect (and (clean ?t) (when (at ?t depot) (visited depot))
                 (forall (?p - place) (when (road depot ?p) (visited ?p)))
                 (scale-up (fuel ?t) 2) (assign (total) 0)))
  (:durative-action drive
    :parameters (?v - vehicle ?a ?b - place)
    :duration (and (>= ?duration (dist ?a ?b)) (<= ?duration (* 2 (dist ?a ?b))))
    :condition (and (at start (at ?v ?a)) (at start (reachable ?v ?b)) (at start (>= (fuel ?v) 1))
                    (over all (open ?b)) (at end (not (= ?a ?b))))
    :effect (and (at start (not (at ?v ?a))) (at end (at ?v ?b))
                 (at end (decrease (fuel ?v) 1)) (at end (increase (total) (dist ?a ?b)))))
  (:durative-action honk
    :parameters (?v - bigtruck)
    :duration (= ?duration 2)
    :condition (over all (clean ?v))
    :effect (at end (increase (total) ?duration)))
)
