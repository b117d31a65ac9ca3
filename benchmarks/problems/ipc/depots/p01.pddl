(define (problem depots-2)
  (:domain depots)
  (:objects
    depot0 - depot
    distributor0 - distributor
    truck0 - truck
    pallet0 pallet1 pallet2 - pallet
    hoist0 hoist1 - hoist
    crate0 crate1 crate2 crate3 - crate)
  (:init
    (= (distance depot0 distributor0) 3)
    (= (distance distributor0 depot0) 9)
    (at truck0 distributor0)
    (= (speed truck0) 8)
    (at hoist0 depot0)
    (available hoist0)
    (= (power hoist0) 6)
    (at hoist1 distributor0)
    (available hoist1)
    (= (power hoist1) 10)
    (at pallet0 depot0)
    (clear pallet0)
    (at pallet1 distributor0)
    (at crate0 distributor0)
    (on crate0 pallet1)
    (at crate1 distributor0)
    (on crate1 crate0)
    (at crate2 distributor0)
    (on crate2 crate1)
    (at crate3 distributor0)
    (on crate3 crate2)
    (clear crate3)
    (at pallet2 distributor0)
    (clear pallet2)
    (= (weight crate0) 28)
    (= (weight crate1) 5)
    (= (weight crate2) 31)
    (= (weight crate3) 28))
  (:goal (and
      (on crate1 pallet0)
      (on crate0 pallet2)))
  (:metric minimize (total-time)))
