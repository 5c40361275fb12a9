"""The airship of the thesis (tables 2.1, 2.2, 3.1 and section 2.3) as one frozen dataclass.

Every field is a primary quantity read from the thesis; what follows from them (inertia, mass
matrices, added mass, buoyancy, excess lift) is computed in `plant.parameters.derived`, never typed
in here. Field names carry their unit.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from plant.parameters.checks import finite, require

GASES_KG_PER_M3 = {"hydrogen": 0.084, "helium": 0.169}   # table 3.1, sea level and 20 C


@dataclass(frozen=True)
class AeroSwitches:
    """Each aerodynamic term of chapter 2.3 on or off (for tests and for studying one effect)."""
    added_mass_coupling: bool = True   # eq 2.15, second term (tau_M)
    hull_viscous: bool = True          # eq 2.29-2.40
    fins: bool = True                  # eq 2.41-2.52
    axial_drag: bool = True            # eq 2.53-2.57
    side_force: bool = True            # eq 2.58-2.60
    opposing_lift: bool = True         # eq 2.61-2.63
    # not in the thesis (docs/plant.md, "Where the yaw damping comes from"):
    hull_rotation: bool = True         # the hull's cross flow from its own rotation, along its length
    # the propellers' drag and the thrust's fall with inflow: off by default, under 0.5 % of table
    # 5.1's and fig 2.8's damping for 7 % of the plant's time (docs/plant.md)
    propellers: bool = False


@dataclass(frozen=True)
class AirshipParams:
    # --- masses, table 2.1 (the gas mass is computed from gas density and hull volume) ---
    hull_mass_kg: float = 5.7
    fins_mass_kg: float = 1.4
    gondola_mass_kg: float = 3.5
    tether_mass_kg: float = 1.0
    gas: str = "hydrogen"
    # Extra mass carried at the gondola: sets the excess lift (REFERENCE 8.7: the thesis's
    # results do not follow from one excess-lift value, so it is a scenario choice).
    ballast_kg: float = 0.0

    # --- geometry, table 2.2 and section 2.3 ---
    volume_m3: float = 14.11
    length_m: float = 8.0
    diameter_m: float = 1.9
    hull_radius_x_m: float = 0.75       # r_hc, average radius of hull mass from body x-axis
    hull_radius_yz_m: float = 2.0       # r_hv, from body y- and z-axes
    gondola_distance_m: float = 1.0     # r_gc, gondola below the centre of volume
    com_below_cov_m: float = 0.9        # r_g (eq 2.7), as the thesis states it
    fin_radius_x_m: float = 0.8         # r_fc, fin COM from body x-axis (also the fin force arm)
    fin_distance_aft_m: float = 3.75    # r_fv, fin COM aft of the COV (also the fin force arm)
    motor_pitch_arm_m: float = 0.65     # eq 2.12: motors 0.65 m below the COV
    motor_yaw_arm_m: float = 0.6        # eq 2.12: motors 0.6 m either side of the centreline

    # --- atmosphere, table 3.1 ---
    air_density_kg_per_m3: float = 1.225
    gravity_mps2: float = 9.81

    # --- added mass, section 2.3.2 ---
    # None: Lamb's prolate-spheroid factors for the fineness ratio L/D (computed); or a triple
    # (k1, k2, k_prime) to use other factors (the thesis read 0.080, 0.870, 0.650 off its fig 2.4).
    inertia_factors: tuple[float, float, float] | None = None
    fin_start_aft_m: float = 3.3        # x_fs: fins span x = -3.3 .. -3.9 m (aft of the COV)
    fin_end_aft_m: float = 3.9          # x_fe
    fin_efficiency: float = 0.35        # eta_f (eq 2.21-2.24)
    fin_body_radius_m: float = 0.5      # R in eq 2.25
    fin_semi_span_m: float = 1.1        # b in eq 2.25-2.26
    fin_k44: float = 1.0                # eq 2.26

    # --- hull viscous cross-flow, section 2.3.3 ---
    # "integrals": eq 2.29/2.37 evaluated on the thesis's hull stations (eq 2.33, 2.34);
    # "printed": the thesis's simplified constants of eq 2.35 and 2.38 (0.89, 1.45, 1.642, 5.085).
    hull_viscous_source: str = "integrals"
    nose_to_cov_m: float = 3.5          # epsilon_m (eq 2.37)
    # Hull stations aft of epsilon_0 (eq 2.32-2.34): position from the nose, loss of cross-section
    # area over the 0.5 m interval, and diameter 2R.
    hull_station_from_nose_m: tuple[float, ...] = (6.5, 7.0, 7.5)
    hull_station_area_loss_m2: tuple[float, ...] = (0.452, 0.396, 0.283)
    hull_station_diameter_m: tuple[float, ...] = (1.065, 0.765, 0.3)
    hull_station_spacing_m: float = 0.5
    hull_finite_length_efficiency: float = 0.62   # eta (eq 2.29)
    cross_flow_drag_coefficient: float = 1.2      # C_DC (eq 2.29)

    # --- fins, section 2.3.4 ---
    fin_area_m2: float = 0.32                     # S_F, one fin
    fin_pressure_slope_per_deg: float = 0.05      # Delta C_p_alpha (eq 2.44)
    # The normal-force coefficient of a fin broadside to the flow (angle of attack 90 deg, as in a
    # spin in still air). Not in the thesis, whose linear slope would give 2.86 x pi/2 = 4.5 there:
    # a flat plate of small aspect ratio normal to the flow has about 1.2 (Hoerner, Fluid-Dynamic
    # Drag, 1965, chapter 3). An estimate from the literature; docs/plant.md deviation 5.
    fin_normal_force_coefficient_90deg: float = 1.2

    # --- drag, side force, lift, sections 2.3.5-2.3.7 ---
    axial_drag_coefficient: float = 0.05          # eq 2.53 at alpha = 0
    axial_drag_coefficient_high_alpha: float = 0.23   # eq 2.54
    side_force_slope: float = 1.2                 # eq 2.60
    opposing_lift_slope: float = 1.0              # eq 2.63

    # --- the hull's profile, for its cross flow in rotation (not in the thesis) ---
    # Diameters at stations every 0.25 m from the nose: the thesis gives only L, D, V_H, the COV
    # 3.5 m from the nose and the three stations of eq 2.34 (6.5, 7.0, 7.5 m: 1.065, 0.765, 0.3 m),
    # kept exactly; the rest is an elliptic nose to the maximum diameter at 2.92 m and a tail
    # D (1 - s^2.98)^1.3, fitted to them: 14.11 m^3 and the centroid 3.52 m from the nose
    # (tested within 0.5 % and 5 cm). An estimate, docs/plant.md "Where the yaw damping comes from".
    hull_profile_from_nose_m: tuple[float, ...] = tuple(0.25 * i for i in range(33))
    hull_profile_diameter_m: tuple[float, ...] = (
        0.0, 0.769, 1.063, 1.271, 1.432, 1.559, 1.66, 1.741, 1.803, 1.849, 1.88, 1.897, 1.9, 1.899,
        1.896, 1.889, 1.876, 1.855, 1.824, 1.783, 1.729, 1.662, 1.579, 1.48, 1.364, 1.231, 1.065,
        0.913, 0.765, 0.538, 0.3, 0.147, 0.0)

    # --- the propellers (not in the thesis: eq 2.12 takes the thrust as commanded) ---
    # Estimates for a small fixed-pitch propeller of the 2.1 N class: its disc, the drag of a
    # stopped or windmilling one on that disc, and the airspeed at which a propeller at full thrust
    # gives none (the thrust falls linearly with the inflow to it). docs/plant.md.
    propeller_diameter_m: float = 0.25
    propeller_stopped_drag_coefficient: float = 0.1
    propeller_zero_thrust_speed_mps: float = 12.0

    # --- the residual yaw damping (not in the thesis's model) ---
    # A linear yaw moment -N_r (r - r_g) (r_g: the air's yaw rate, Dryden's rotational gust) for
    # what the physical terms leave: the fins, the hull's cross flow in rotation and the propellers
    # explain about a quarter of table 5.1's three pulses. The value is fitted to the pulses through
    # the motors' lag (docs/plant.md, "Where the yaw damping comes from": the evidence, and the
    # share of the total it is). An empirical parameter; 0 leaves only the physical terms.
    yaw_damping_nm_s_per_rad: float = 14.0

    aero: AeroSwitches = field(default_factory=AeroSwitches)
    # Which velocity the added-mass coupling (eq 2.15, tau_M) uses:
    # "ground": V of eq 2.1, the velocity over the ground, as the thesis writes it. A tethered
    #           airship at rest in steady wind then has no Munk moment, and its fins and hull turn
    #           it into the wind (the thesis's simulation 1).
    # "air":    the velocity relative to the air (potential-flow theory; Galilean invariant). The
    #           Munk moment (k2 - k1) rho V_H V^2 sin(b) cos(b) then outweighs the thesis's fins and
    #           hull at small sideslip: the airship settles about 50 deg off the wind (docs/plant.md).
    added_mass_velocity: str = "ground"

    # --- ground contact (not in the thesis: its simulation 1 starts on the ground) ---
    # The gondola's underside touches a flat ground plane z = 0 through a stiff spring-damper
    # with regularised Coulomb friction.
    ground_contact: bool = True
    ground_stiffness_n_per_m: float = 2000.0
    ground_damping_ns_per_m: float = 300.0
    ground_friction_coefficient: float = 0.6
    ground_friction_speed_mps: float = 0.05   # below this the friction is viscous (no stick-slip)

    def __post_init__(self):
        for name in _POSITIVE:
            v = finite(name, getattr(self, name))
            require(name, v > 0, "must be > 0", v)
        for name in _NON_NEGATIVE:
            v = finite(name, getattr(self, name))
            require(name, v >= 0, "must be >= 0", v)
        require("gas", self.gas in GASES_KG_PER_M3, f"expected one of {', '.join(GASES_KG_PER_M3)}", self.gas)
        require("length_m", self.length_m > self.diameter_m, "must exceed diameter_m (a prolate hull)",
                self.length_m)
        require("fin_end_aft_m", self.fin_end_aft_m > self.fin_start_aft_m, "must exceed fin_start_aft_m",
                self.fin_end_aft_m)
        require("hull_viscous_source", self.hull_viscous_source in ("integrals", "printed"),
                "expected 'integrals' or 'printed'", self.hull_viscous_source)
        require("added_mass_velocity", self.added_mass_velocity in ("ground", "air"),
                "expected 'ground' or 'air'", self.added_mass_velocity)
        for name in ("hull_profile_from_nose_m", "hull_profile_diameter_m"):
            require(name, len(getattr(self, name)) >= 2, "needs at least 2 values", getattr(self, name))
            for i, v in enumerate(getattr(self, name)):
                require(f"{name}[{i}]", finite(f"{name}[{i}]", v) >= 0, "must be >= 0", v)
        require("hull_profile_diameter_m", len(self.hull_profile_diameter_m) == len(self.hull_profile_from_nose_m),
                f"needs {len(self.hull_profile_from_nose_m)} values like hull_profile_from_nose_m",
                self.hull_profile_diameter_m)
        st = self.hull_profile_from_nose_m
        require("hull_profile_from_nose_m", all(a < b for a, b in zip(st, st[1:])) and st[-1] <= self.length_m,
                "must increase along the hull, within [0, length_m]", st)
        n = len(self.hull_station_from_nose_m)
        for name in ("hull_station_area_loss_m2", "hull_station_diameter_m"):
            require(name, len(getattr(self, name)) == n, f"needs {n} values like hull_station_from_nose_m",
                    getattr(self, name))
        # eq 2.32-2.34: stations lie on the hull, and each loses area over its interval (the hull
        # narrows towards the tail); a negative loss or diameter would turn the cross-flow lift round.
        for i, x in enumerate(self.hull_station_from_nose_m):
            require(f"hull_station_from_nose_m[{i}]", 0 <= finite(f"hull_station_from_nose_m[{i}]", x) <= self.length_m,
                    "must lie on the hull, in [0, length_m]", x)
        for name in ("hull_station_area_loss_m2", "hull_station_diameter_m"):
            for i, v in enumerate(getattr(self, name)):
                require(f"{name}[{i}]", finite(f"{name}[{i}]", v) >= 0, "must be >= 0", v)
        if self.inertia_factors is not None:
            require("inertia_factors", len(self.inertia_factors) == 3, "expected 3 values", self.inertia_factors)
            require("inertia_factors", all(0 <= finite("inertia_factors", k) <= 1 for k in self.inertia_factors),
                    "each factor must be in [0, 1]", self.inertia_factors)

    @property
    def gas_density_kg_per_m3(self) -> float:
        return GASES_KG_PER_M3[self.gas]


# fields that must be > 0 (the other numbers may be zero)
_POSITIVE = (
    "hull_mass_kg", "fins_mass_kg", "gondola_mass_kg", "volume_m3", "length_m", "diameter_m",
    "air_density_kg_per_m3", "gravity_mps2", "fin_semi_span_m", "hull_station_spacing_m",
    "ground_stiffness_n_per_m", "ground_friction_speed_mps", "fin_end_aft_m",
    "propeller_zero_thrust_speed_mps",
)
_NON_NEGATIVE = (
    "tether_mass_kg", "ballast_kg", "hull_radius_x_m", "hull_radius_yz_m", "gondola_distance_m",
    "com_below_cov_m", "fin_radius_x_m", "fin_distance_aft_m", "motor_pitch_arm_m", "motor_yaw_arm_m",
    "fin_start_aft_m", "fin_efficiency", "fin_body_radius_m", "fin_k44", "nose_to_cov_m",
    "hull_finite_length_efficiency", "cross_flow_drag_coefficient", "fin_area_m2",
    "fin_pressure_slope_per_deg", "axial_drag_coefficient", "axial_drag_coefficient_high_alpha",
    "side_force_slope", "opposing_lift_slope", "ground_damping_ns_per_m", "ground_friction_coefficient",
    "yaw_damping_nm_s_per_rad", "fin_normal_force_coefficient_90deg", "propeller_diameter_m",
    "propeller_stopped_drag_coefficient",
)
