"""Sensor plugins: the Vicon, BlazePose and OpenPose skeletons, each a :class:`rehabgp.spaces.SensorSpec`.

Registered under the entry-point group ``rehabgp.sensors`` (``docs/sensor_plugins.md``)::

    vicon = "rehabgp_plugins.sensors.vicon:VICON"
    blazepose = "rehabgp_plugins.sensors.blazepose:BLAZEPOSE"
    openpose = "rehabgp_plugins.sensors.openpose:OPENPOSE"

Each names its joints, body frame, body parts (``left_arm``, ``right_arm``, ``spine``, as the
Kinect's), joint roles and file format; ``rehabgp.spaces.SensorSpace(name)`` is its space.
"""
