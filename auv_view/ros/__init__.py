"""The live view's ROS layer: the node that feeds :class:`auv_view.live.LiveView`."""
