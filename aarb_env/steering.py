"""Steering system: steering wheel, column and rack with electric power steering (EPS), driven by the
hand torque, the EPS assist and the steering moment of the front tyres about their kingpins.

The thesis models no steering system; this one follows Gillespie (1992), Fundamentals of Vehicle
Dynamics, ch. 8, with its SAE signs turned to ISO 8855 (steer and moments positive to the left):

    J * d(omega)/dt = (1 + k_assist) * T_hand + M_kingpin / i_s - c * omega
    M_kingpin = -(t_p + t_c) * (F_y,fl + F_y,fr)                 aligning moment of the lateral forces
                - (F_z,fl + F_z,fr) * d * sin(lambda) * delta    lift of the front (kingpin inclination)
                - (F_z,fl - F_z,fr) * d * sin(nu)                vertical loads through the caster angle

with steering-wheel angle delta_sw [rad], rate omega [rad/s], road-wheel angle delta = delta_sw / i_s,
pneumatic and caster trails t_p, t_c [m], scrub radius d [m], kingpin inclination lambda and caster
angle nu [rad]. The last term is the thesis's research question (1.3): a difference of the front wheels'
normal loads (which the bar's front roll torque creates) turns the steering wheel. Without it a free
wheel settles where the front lateral force vanishes and the bar has no steady-state authority over yaw.
"""

from __future__ import annotations

import math

from aarb_env.linear import Lin
from aarb_env.tyres import static_wheel_loads
from aarb_env.vehicle import VehicleParams

STATES = ("steering_wheel_angle", "steering_wheel_rate")
"""Steering-wheel angle [rad] and rate [rad/s], positive to the left."""


def kingpin_moment(params: VehicleParams, lateral_force_fl: Lin, lateral_force_fr: Lin,
                   load_change_fl: Lin, load_change_fr: Lin, road_wheel_angle: Lin) -> Lin:
    """Steering moment of the two front wheels about their kingpins [N m], positive steers left.

    Loads enter as changes from the static load (the static loads' caster moments cancel left to right)."""
    kc, steering = params.kinematics, params.steering
    trail = steering.pneumatic_trail_m + kc.caster_trail_m
    static_front = 2 * static_wheel_loads(params)[0]
    aligning = -trail * (lateral_force_fl + lateral_force_fr)
    lift = -(static_front * kc.scrub_radius_m * math.sin(kc.kingpin_inclination_rad)) * road_wheel_angle
    caster = -(kc.scrub_radius_m * math.sin(kc.caster_angle_rad)) * (load_change_fl - load_change_fr)
    return aligning + lift + caster


def column_acceleration(params: VehicleParams, hand_torque: Lin, kingpin: Lin, rate: Lin) -> Lin:
    """Angular acceleration of the steering wheel [rad/s^2] from the hand torque [N m] (amplified by the
    EPS assist), the kingpin moment [N m] (through the steering ratio) and viscous damping."""
    s = params.steering
    return (1.0 / s.inertia_kgm2) * ((1.0 + s.assist_gain) * hand_torque + (1.0 / s.ratio) * kingpin
                                     - s.damping_nms_per_rad * rate)
