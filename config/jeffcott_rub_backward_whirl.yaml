scenario:
  name: jeffcott_rub_backward_whirl
  description: >-
    Jeffcott rotor with rotor-stator rub, the same rotor and speed as jeffcott_rub_forward_rub
    (Omega = 300 rad/s) but dry friction (mu = 0.2): the synchronous full rub is unstable and
    the disc goes into backward whirl, the dry friction whip of eq. (10), at 403.6 rad/s
    (predicted 405.0 rad/s, just above omega_n = 316 rad/s and independent of the speed),
    with the forward 1X unbalance response on top and intermittent contact; Lyapunov exponent
    about 0 (a self-excited whirl).
model:
  name: jeffcott_rub
  params: {Omega: 300.0, mu: 0.2}
speed: {profile: constant}   # value: the nominal model.params.Omega [rad/s]
simulation: {sample_rate: 10000.0, settle_time: 2.0, duration: 20.0, lyapunov_period: 5.0}
diagnostics: {window: 4.0, update_period: 1.0, channels: [x_disc, y_disc]}
