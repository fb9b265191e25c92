"""Run summaries and plots (pure: numpy and matplotlib, no rclpy)."""

from tuner.report.summary import RunSummary, summarize

__all__ = ["RunSummary", "summarize"]
