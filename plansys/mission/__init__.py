"""Missions of the social-navigation study: world set-up, PDDL and BT runners, experiments."""
