(define (problem crewplanning-3)
  (:domain crewplanning)
  (:objects
    c0 - crewmember
    d0 d1 d2 d3 - day
    f0 f1 f2 - filter
    pa0 pa1 pa2 pa3 - payload
    e0 e1 - equipment)
  (:init
    (next d0 d1)
    (next d1 d2)
    (next d2 d3)
    (done_sleep c0 d0)
    (unused e0)
    (unused e1)
    (filter_due f0 d2)
    (filter_due f1 d1)
    (filter_due f2 d2))
  (:goal (and
      (done_sleep c0 d3)
      (changed f0 d2)
      (changed f1 d1)
      (changed f2 d2)
      (payload_done pa0)
      (payload_done pa1)
      (payload_done pa2)
      (payload_done pa3)))
  (:metric minimize (total-time)))
