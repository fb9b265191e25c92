"""The results page of ``auv-tuner reproduce`` and its studies section (pure, no rclpy).

Run summaries and run figures are scoring's: :mod:`auv_score.summary`, :mod:`auv_score.plots`.
"""
