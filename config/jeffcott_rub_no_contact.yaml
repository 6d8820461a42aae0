scenario:
  name: jeffcott_rub_no_contact
  description: >-
    Jeffcott rotor with rotor-stator rub (Black 1968; Choy & Padovan 1987), below the clearance:
    speed Omega = 150 rad/s (0.47 omega_n), unbalance e = 100 um, 5 % damping. The unbalance
    response, eq. (6), is a forward synchronous circle of radius 29.0 um, well inside the
    0.2 mm clearance: no contact (F_N = 0), one spectral line at 1X, one stroboscopic point,
    largest Lyapunov exponent -zeta omega_n = -15.8 1/s.
model:
  name: jeffcott_rub
  params: {Omega: 150.0, mu: 0.05}
speed: {profile: constant}   # value: the nominal model.params.Omega [rad/s]
simulation: {sample_rate: 10000.0, settle_time: 1.0, duration: 20.0, lyapunov_period: 5.0}
diagnostics: {window: 4.0, update_period: 1.0, channels: [x_disc, y_disc]}
