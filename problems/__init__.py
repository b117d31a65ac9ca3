"""PDDL problems shipped with plansys (data package ``plansys.problems``; see plansys.resources)."""
