"""The social-navigation study as an application of plansys (installed as ``plansys.apps.socialnav``).

The study "Impact of decision-making system in social navigation": the scene (robot tiago
at home, person1), the PDDL and BT missions over one embedded world, the scenarios and
trial rows, the experiments (parallel, paired trials, summaries beside the study's
published values), reaction-time measurements, plots and the ``plansys experiment`` /
``plansys bench reaction`` commands. It depends on the framework (executor, planner, bt
runner), the skills and the social executor plugins; nothing in the framework imports it.
"""
