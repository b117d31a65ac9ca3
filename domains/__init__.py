"""PDDL domains shipped with plansys (data package ``plansys.domains``; see plansys.resources)."""
