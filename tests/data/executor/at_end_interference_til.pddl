; The light comes on by itself at t=3 (a timed initial literal).
(define (problem lamp_til)
  (:domain lamp)
  (:objects ann - person)
  (:init (at 3 (light_on)))
  (:goal (and (book_read ann))))
