; Satellite, temporal (in the style of IPC 2002 "time"): satellites slew between
; directions, power and calibrate their instruments, and take images in given modes.
(define (domain satellite)
  (:requirements :typing :durative-actions :fluents)
  (:types satellite direction instrument mode - object)
  (:predicates (on_board ?i - instrument ?s - satellite) (supports ?i - instrument ?m - mode)
               (pointing ?s - satellite ?d - direction) (power_avail ?s - satellite)
               (power_on ?i - instrument) (calibrated ?i - instrument)
               (have_image ?d - direction ?m - mode) (calibration_target ?i - instrument ?d - direction))
  (:functions (slew_time ?a ?b - direction) (calibration_time ?i - instrument ?d - direction))
  (:durative-action turn_to
    :parameters (?s - satellite ?to ?from - direction)
    :duration (= ?duration (slew_time ?from ?to))
    :condition (at start (pointing ?s ?from))
    :effect (and (at start (not (pointing ?s ?from))) (at end (pointing ?s ?to))))
  (:durative-action switch_on
    :parameters (?i - instrument ?s - satellite)
    :duration (= ?duration 2)
    :condition (and (over all (on_board ?i ?s)) (at start (power_avail ?s)))
    :effect (and (at end (power_on ?i)) (at start (not (calibrated ?i))) (at start (not (power_avail ?s)))))
  (:durative-action switch_off
    :parameters (?i - instrument ?s - satellite)
    :duration (= ?duration 1)
    :condition (and (over all (on_board ?i ?s)) (at start (power_on ?i)))
    :effect (and (at start (not (power_on ?i))) (at end (power_avail ?s))))
  (:durative-action calibrate
    :parameters (?s - satellite ?i - instrument ?d - direction)
    :duration (= ?duration (calibration_time ?i ?d))
    :condition (and (over all (on_board ?i ?s)) (over all (calibration_target ?i ?d))
                    (at start (pointing ?s ?d)) (over all (power_on ?i)) (at end (power_on ?i)))
    :effect (at end (calibrated ?i)))
  (:durative-action take_image
    :parameters (?s - satellite ?d - direction ?i - instrument ?m - mode)
    :duration (= ?duration 7)
    :condition (and (over all (calibrated ?i)) (over all (on_board ?i ?s)) (over all (supports ?i ?m))
                    (over all (power_on ?i)) (over all (pointing ?s ?d)) (at end (power_on ?i)))
    :effect (at end (have_image ?d ?m)))
)
