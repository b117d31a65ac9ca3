"""The social-navigation study as an application of plansys (installed as ``plansys.apps.socialnav``).

The study "Impact of decision-making system in social navigation": the scene (robot tiago
at home, person1), the PDDL and BT missions over one embedded world, the scenarios and
trial rows, the experiments (parallel, paired trials, summaries beside the study's
published values), reaction-time measurements, plots and the ``plansys experiment`` /
``plansys bench reaction`` commands. It depends on the framework (executor, planner, bt
runner), the skills and the social executor plugins; nothing in the framework imports it.
"""

import os as _os

# OpenBLAS's idle threads spin for 2^28 cycles (~0.1 s) after each multi-threaded call before
# they sleep: a TEB trial's occasional threaded solve (LM systems of 100+ unknowns) then took
# CPU from the trial itself and from the other worker. 2^18 cycles (~0.1 ms) lets them sleep
# at once. Same thread count, so the same split of the work and the same results. OpenBLAS
# reads it when it loads (numpy's import): set here, before any study module imports numpy.
# A value in the environment wins.
_os.environ.setdefault("OPENBLAS_THREAD_TIMEOUT", "18")
