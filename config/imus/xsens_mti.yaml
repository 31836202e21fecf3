# Xsens MTi-100-class MEMS IMU (MTi-100/200/300), at a 100 Hz output rate.
# Source: the Xsens MTi-100 series datasheet figures, converted to the continuous-time (Kalibr)
# units vinav uses. g = 9.80665 m/s^2, 1 deg = pi/180 rad.
#
#   gyro noise density   0.01 deg/s/sqrt(Hz)  * pi/180          = 1.745329e-4 rad/s/sqrt(Hz)
#   accel noise density  60 ug/sqrt(Hz)       * 9.80665e-6      = 5.883990e-4 m/s^2/sqrt(Hz)
#   gyro in-run bias stability  10 deg/h = 10/3600 deg/s * pi/180 = 4.848137e-5 rad/s
#   accel in-run bias stability 15 ug    = 15 * 9.80665e-6        = 1.470998e-4 m/s^2
#
# The datasheet gives the in-run bias stability (the floor of the Allan deviation), not a bias
# random walk, and no correlation time. vinav models each bias here as a first-order Gauss-Markov
# process whose steady-state sigma is the bias stability, with an ASSUMED correlation time
# tau = 100 s (not from the datasheet). Its driving noise density is
#   random_walk = sigma_b * sqrt(2 / tau):
#   gyro  4.848137e-5 * sqrt(0.02) = 6.856301e-6 rad/s^2/sqrt(Hz)
#   accel 1.470998e-4 * sqrt(0.02) = 2.080305e-5 m/s^3/sqrt(Hz)
# A filter that treats the bias as a pure random walk (tau ignored) with this density lets the
# bias wander by sigma_b in tau/2 = 50 s. Datasheet figures are best-case: a real unit, mounted on a
# vibrating robot, usually needs these densities inflated (measure with an Allan variance first).
name: xsens_mti
rate_hz: 100.0                    # Hz, the output rate configured on the unit (set to yours)
gyro_noise_density: 1.745329e-4   # rad/s/sqrt(Hz)   (0.01 deg/s/sqrt(Hz))
gyro_random_walk: 6.856301e-6     # rad/s^2/sqrt(Hz) (Gauss-Markov driving density, see above)
accel_noise_density: 5.883990e-4  # m/s^2/sqrt(Hz)   (60 ug/sqrt(Hz))
accel_random_walk: 2.080305e-5    # m/s^3/sqrt(Hz)   (Gauss-Markov driving density, see above)
gyro_bias_tau: 100.0              # s, assumed correlation time of the gyro bias
accel_bias_tau: 100.0             # s, assumed correlation time of the accel bias
gyro_bias_init_sigma: 0.01        # rad/s, prior on the initial gyro bias (vinav's default, not from the datasheet)
accel_bias_init_sigma: 0.1        # m/s^2, prior on the initial accel bias (vinav's default, not from the datasheet)
