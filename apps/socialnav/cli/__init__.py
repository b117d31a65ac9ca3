"""The study's sub-commands (``plansys experiment``, ``plansys bench reaction``), registered by
name in :data:`plansys.cli.main.COMMANDS` and imported only when they run."""
