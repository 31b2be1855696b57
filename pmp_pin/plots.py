"""Figures of a run (placeholder until the figure module lands)."""


def write_figures(result, folder):
    """Write the run's figures into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
