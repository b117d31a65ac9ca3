; Peg solitaire, temporal (in the style of IPC 2008): a peg jumps over a neighbour into a
; free hole in line, and the neighbour is removed; leave one peg in the centre.
(define (domain pegsol)
  (:requirements :typing :durative-actions)
  (:types location - object)
  (:predicates (in-line ?a ?b ?c - location) (occupied ?l - location) (free ?l - location))
  (:durative-action jump
    :parameters (?from ?over ?to - location)
    :duration (= ?duration 1)
    :condition (and (over all (in-line ?from ?over ?to)) (at start (occupied ?from))
                    (at start (occupied ?over)) (at start (free ?to)))
    :effect (and (at start (not (occupied ?from))) (at start (not (occupied ?over)))
                 (at start (not (free ?to))) (at end (free ?from)) (at end (free ?over))
                 (at end (occupied ?to))))
)
