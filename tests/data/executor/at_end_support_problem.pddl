(define (problem dinner)
  (:domain kitchen)
  (:init (stove_free))
  (:goal (and (served) (meal_ready))))
