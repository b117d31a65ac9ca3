"""Applications built on plansys (installed as ``plansys.apps``).

Each application depends on the framework (``plansys.*``, the skills and the executor
plugins); nothing in the framework imports an application.
"""
