(define (problem crewplanning-5)
  (:domain crewplanning)
  (:objects
    c0 c1 - crewmember
    d0 d1 d2 d3 d4 d5 - day
    f0 f1 f2 f3 f4 - filter
    pa0 pa1 pa2 pa3 pa4 pa5 - payload
    e0 e1 - equipment)
  (:init
    (next d0 d1)
    (next d1 d2)
    (next d2 d3)
    (next d3 d4)
    (next d4 d5)
    (done_sleep c0 d0)
    (done_sleep c1 d0)
    (unused e0)
    (unused e1)
    (filter_due f0 d1)
    (filter_due f1 d2)
    (filter_due f2 d3)
    (filter_due f3 d3)
    (filter_due f4 d4))
  (:goal (and
      (done_sleep c0 d5)
      (done_sleep c1 d5)
      (changed f0 d1)
      (changed f1 d2)
      (changed f2 d3)
      (changed f3 d3)
      (changed f4 d4)
      (payload_done pa0)
      (payload_done pa1)
      (payload_done pa2)
      (payload_done pa3)
      (payload_done pa4)
      (payload_done pa5)))
  (:metric minimize (total-time)))
