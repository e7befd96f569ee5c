"""Protocol names as the paper writes them; RRS with another reversal angle is its own series."""
import math

ORDER = ("ss", "os", "rs", "rrs")
NAMES = {"ss": "SS", "os": "OS", "rs": "RS", "rrs": "RRS"}
LONG_NAMES = {"ss": "steady shear", "os": "oscillatory shear", "rs": "rotary shear",
              "rrs": "reversible rotary shear"}
PERIODIC = ("os", "rs", "rrs")


def _theta0_in_pi(theta0):
    return f"{theta0 / math.pi:g}"


def is_default_theta0(theta0):
    # The paper's RRS reverses after half a turn (theta0 = pi); NULL means that default.
    return theta0 is None or math.isclose(theta0, math.pi, rel_tol=1e-9)


def series_key(protocol, theta0):
    """Stable identifier of a protocol series: 'os', 'rrs', 'rrs_theta0_2pi'."""
    if protocol == "rrs" and not is_default_theta0(theta0):
        return f"rrs_theta0_{_theta0_in_pi(theta0)}pi"
    return protocol


def series_name(protocol, theta0):
    """Display name: 'OS', 'RRS', 'RRS (θ0 = 2π)'."""
    if protocol == "rrs" and not is_default_theta0(theta0):
        return f"RRS (θ0 = {_theta0_in_pi(theta0)}π)"
    return NAMES[protocol]


def series_tex(protocol, theta0):
    if protocol == "rrs" and not is_default_theta0(theta0):
        return rf"RRS ($\theta_0 = {_theta0_in_pi(theta0)}\pi$)"
    return NAMES[protocol]


def sort_key(key):
    """Order series as the paper does: SS, OS, RS, RRS, then RRS with other reversal angles."""
    base = key.split("_", 1)[0]
    return (ORDER.index(base) if base in ORDER else len(ORDER), key)
