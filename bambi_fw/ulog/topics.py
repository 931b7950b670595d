"""The topics the SITL logs, laid out like PX4's uORB messages (names and units as PX4's).

Frames: NED positions (m), velocities (m/s), accelerations (m/s^2) about the EKF origin;
yaw/heading NED (rad); thrust normalised (hover about 0.5), NED; distances in cm as in
OBSTACLE_DISTANCE, except the avoidance topic which follows the 2018 message (m).
"""

from __future__ import annotations

from bambi_fw.ulog.writer import Field, Topic

TS = Field("uint64_t", "timestamp")

VEHICLE_LOCAL_POSITION = Topic("vehicle_local_position", (
    TS, Field("double", "ref_lat"), Field("double", "ref_lon"),
    Field("float", "x"), Field("float", "y"), Field("float", "z"),
    Field("float", "vx"), Field("float", "vy"), Field("float", "vz"),
    Field("float", "ax"), Field("float", "ay"), Field("float", "az"),
    Field("float", "heading"), Field("float", "ref_alt"),
    Field("bool", "xy_valid"), Field("bool", "z_valid"),
))

VEHICLE_LOCAL_POSITION_SETPOINT = Topic("vehicle_local_position_setpoint", (
    TS, Field("float", "x"), Field("float", "y"), Field("float", "z"),
    Field("float", "yaw"), Field("float", "yawspeed"),
    Field("float", "vx"), Field("float", "vy"), Field("float", "vz"),
    Field("float", "acceleration", 3), Field("float", "thrust", 3),
))

OBSTACLE_DISTANCE = Topic("obstacle_distance", (
    TS, Field("float", "increment"), Field("float", "angle_offset"),
    Field("uint16_t", "distances", 72), Field("uint16_t", "min_distance"),
    Field("uint16_t", "max_distance"), Field("uint8_t", "frame"), Field("uint8_t", "sensor_type"),
))

#: the 2018 fork's topic (seed-code.md §2.7), original spellings kept
VEHICLE_COLLISION_AVOIDANCE_THRUST = Topic("vehicle_collision_avoidance_thrust", (
    TS, Field("float", "desired_thrust", 3), Field("float", "lowest_obstacle_distance"),
    Field("float", "lowest_obstacle_distance_filtered"),
    Field("float", "colission_avoidance_thrust_x"), Field("float", "colission_avoidance_thrust_y"),
    Field("float", "thrust_setpoint_x"), Field("float", "thrust_setpoint_y"),
    Field("uint8_t", "flags"), Field("uint8_t", "_padding0", 3),
))

VEHICLE_STATUS = Topic("vehicle_status", (
    TS, Field("uint32_t", "custom_mode"), Field("uint8_t", "nav_state"),
    Field("uint8_t", "arming_state"), Field("bool", "failsafe"), Field("uint8_t", "_padding0", 5),
))

SITL_TOPICS = (VEHICLE_LOCAL_POSITION, VEHICLE_LOCAL_POSITION_SETPOINT, OBSTACLE_DISTANCE,
               VEHICLE_COLLISION_AVOIDANCE_THRUST, VEHICLE_STATUS)
