def test_interface_imports():
    from auv_sim_node import interface
    assert interface.ODOM.msg_type == "nav_msgs/msg/Odometry"
