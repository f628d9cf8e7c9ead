# The ARRS of seed 000, Fig. 1: a hexagonal cylinder (spin axis body +y) with a ring of six
# rectangular solar panels in the plane of its +y end, one on each face, extending radially.
# The built-in surface model (spacecraft.surfaces: arrs, spacecraft_sim.surfaces.arrs_surface_model),
# in the layout of any scenario's surface model (spacecraft_sim.surfaces.spec.FROM_DICT_LAYOUT).
#
# The dimensions are not in the paper: every one is ASSUMED (reasons in docs/pressure_torques.md).
# They give seed 000's solar torque, 2.75e-6 ft lb (3.76e-6 N m with P = 4.788e-6 Pa, the sun 45 deg
# above the spin plane on the panel side) and its aerodynamic peak, 3.0e-6 ft lb (4.03e-6 N m at
# 500 km: rho = 6.967e-13 kg/m^3, V = 7612.6 m/s, C = 2, angle of attack 5 deg).
# scenarios/arrs.yaml then fits the panels' windmill twist and C (docs/table2.md).
name: ARRS
drag_coefficient: 2.0
optics: {reflection_coefficient: 0.1}   # eps0, the specularly reflected fraction, every surface
parts:
  - type: cylinder
    name: body
    sides: 6
    # W, the hexagon's side = its circumradius: 1.6 m across the corners, 1.39 m across the flats
    radius: 0.8 m
    # L = L1 + L2
    length: 1.0 m
    axis: [0, 1, 0]
    # mid-length at the centre of mass (L1 = L2 = 0.5 m): the side area is centred on it, so that the
    # aerodynamic torque vanishes at zero angle of attack, as Fig. 8's "two periods of nulls over one
    # orbit" requires
    centre: [0 m, 0 m, 0 m]
  - type: panel_ring
    name: solar_panels
    n: 6
    # from the faces: the hexagon's apothem, W cos(30 deg) = 3^(1/2) W / 2
    inner_radius: 0.692820323027551 m
    # d
    width: 0.6 m
    # h, radial: from the face at the apothem to 1.50 m from the axis
    length: 0.81 m
    # in the plane of the +y end, L2 from the centre of mass
    centre: [0 m, 0.5 m, 0 m]
    axis: [0, 1, 0]
