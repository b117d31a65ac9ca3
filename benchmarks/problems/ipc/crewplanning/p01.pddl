(define (problem crewplanning-2)
  (:domain crewplanning)
  (:objects
    c0 - crewmember
    d0 d1 d2 - day
    f0 f1 - filter
    pa0 pa1 pa2 - payload
    e0 - equipment)
  (:init
    (next d0 d1)
    (next d1 d2)
    (done_sleep c0 d0)
    (unused e0)
    (filter_due f0 d1)
    (filter_due f1 d2))
  (:goal (and
      (done_sleep c0 d2)
      (changed f0 d1)
      (changed f1 d2)
      (payload_done pa0)
      (payload_done pa1)
      (payload_done pa2)))
  (:metric minimize (total-time)))
