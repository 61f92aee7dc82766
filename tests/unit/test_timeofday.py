import numpy as np
import pytest

from synthgen.core.timeofday import HoursError, NAMED_HOURS, Site, parse_hours, period, sample_hour, sun_position


@pytest.mark.parametrize("text,expected", [
    ("day", NAMED_HOURS["day"]), ("night", NAMED_HOURS["night"]), ("6-9", (6.0, 9.0)),
    ("20.5", (20.5, 20.5)), ("20:30", (20.5, 20.5)), ("22-2", (22.0, 2.0)), (" 7 - 8.5 ", (7.0, 8.5)),
])
def test_parse_hours(text, expected):
    assert parse_hours(text) == pytest.approx(expected)


@pytest.mark.parametrize("bad", ["noon", "25", "-3", "6-", "a-b", "12:75", "", "1-2-3"])
def test_bad_hours(bad):
    with pytest.raises(HoursError):
        parse_hours(bad)


def test_sample_hour_wraps_midnight():
    rng = np.random.default_rng(0)
    hours = [sample_hour((22.0, 2.0), rng) for _ in range(200)]
    assert all(h >= 22.0 or h <= 2.0 for h in hours)
    assert sample_hour((20.5, 20.5), rng) == 20.5


def test_sun_position_paaspop_april():
    site = Site()
    el_noon, az_noon = sun_position(13.7, site)      # solar noon ~13:40 CEST
    assert 40 < el_noon < 46 and 170 < az_noon < 190
    el_night, _ = sun_position(23.0, site)
    assert el_night < -15
    el_morning, az_morning = sun_position(8.0, site)
    assert 0 < el_morning < 12 and 80 < az_morning < 110
    assert period(el_noon) == "day" and period(el_night) == "night" and period(-3.0) == "twilight"


def test_named_ranges_match_their_names():
    for name, (lo, hi) in NAMED_HOURS.items():
        for h in np.linspace(lo, hi, 5):
            elevation = sun_position(h)[0]
            if name == "day":
                assert period(elevation) == "day", h
            elif name == "night":
                assert period(elevation) == "night", h
            else:  # dawn and dusk straddle sunrise/sunset
                assert -8.0 < elevation < 8.0, (name, h, elevation)
