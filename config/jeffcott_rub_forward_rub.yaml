scenario:
  name: jeffcott_rub_forward_rub
  description: >-
    Jeffcott rotor with rotor-stator rub near the critical speed: Omega = 300 rad/s
    (0.95 omega_n), where the free unbalance response (653 um) would exceed the 0.2 mm
    clearance, with a smooth contact (mu = 0.05). The disc settles on the forward synchronous
    full annular rub of eqs. (7), (8): a circle of radius 206.6 um pressed on the stator with
    F_N = 66 N, whirling at 1X, stable (largest Floquet and Lyapunov exponent -4.35 1/s).
model:
  name: jeffcott_rub
  params: {Omega: 300.0, mu: 0.05}
speed: {profile: constant}   # value: the nominal model.params.Omega [rad/s]
simulation: {sample_rate: 10000.0, settle_time: 2.0, duration: 20.0, lyapunov_period: 5.0}
diagnostics: {window: 4.0, update_period: 1.0, channels: [x_disc, y_disc]}
