import pytest

from gaitopt.gait.feedback import ContactDetector, ContactSettings, gyro_foot_correction


def test_gyro_correction_form():
    # theta_r += Lambda * K_r * omega_r ; theta_p += K_p * omega_p
    assert gyro_foot_correction(0.5, 0.2, 0.1, 0.3, -1) == pytest.approx((-0.05, 0.06))
    assert gyro_foot_correction(0.5, 0.2, 0.1, 0.3, 1) == pytest.approx((0.05, 0.06))
    assert gyro_foot_correction(0.5, 0.2, 0.0, 0.0, 1) == (0.0, 0.0)


def test_contact_needs_rising_edge_with_hysteresis():
    det = ContactDetector(ContactSettings(release_n=0.5, strike_n=6.0, window_rad=0.8))
    # loaded from the start: no edge, no strike
    assert not any(det.update(f, 0.0) for f in (10.0, 12.0, 9.0))
    # chatter between the thresholds does not re-arm
    assert not any(det.update(f, 0.0) for f in (3.0, 7.0, 2.0, 8.0))
    # lift-off then landing: exactly one strike
    hits = [det.update(f, 0.1) for f in (0.2, 0.1, 3.0, 7.0, 9.0, 4.0, 8.0)]
    assert hits == [False, False, False, True, False, False, False]


def test_contact_outside_the_landing_window_is_ignored():
    det = ContactDetector(ContactSettings(window_rad=0.8))
    det.update(0.0, -2.0)
    assert det.update(10.0, -2.0) is False  # mid swing: implausible
    det.update(0.0, 0.0)
    assert det.update(10.0, 0.5) is True


def test_a_bouncing_heel_strikes_once_per_landing_window():
    det = ContactDetector(ContactSettings(window_rad=0.8))
    det.update(0.0, -0.5)
    assert det.update(10.0, -0.4) is True
    # the heel bounces off and lands again within the same window
    assert det.update(0.0, -0.3) is False
    assert det.update(10.0, -0.2) is False
    # next step: the window is left and entered again
    det.update(0.0, 2.0)
    det.update(0.0, -0.6)
    assert det.update(10.0, -0.5) is True
