"""Reference values of the shear and bulk viscosities (crates/closures/src/viscosity.rs), written
independently of the Rust code: in engineering units (particle density rho_p, diameter sigma,
granular temperature theta, solid fraction alpha), each viscosity split into its kinetic,
collisional and bulk-like parts as the papers present them, then made dimensionless (m = d = 1:
sigma = 1, rho_p = 6/pi, theta = T*). Not a published table: a second implementation whose
agreement with the first checks the arithmetic; the formulas themselves are checked by the
limits in crates/closures/tests/viscosity.rs.

Garzo & Dufty, Phys. Rev. E 59, 5895 (1999), first Sonine order; Lun, Savage, Jeffrey &
Chepurniy, J. Fluid Mech. 140, 223 (1984); chi of Carnahan & Starling, (1 - alpha/2)/(1 - alpha)^3.

    python3 data/reference/viscosities/generate.py > data/reference/viscosities/viscosities.csv
"""

import math

RHO_P = 6 / math.pi   # m = rho_p pi sigma^3 / 6 = 1
SIGMA = 1.0


def chi_cs(alpha):
    return (1 - alpha / 2) / (1 - alpha) ** 3


def sonine_c(e):
    return 32 * (1 - e) * (1 - 2 * e * e) / (81 - 17 * e + 30 * e * e * (1 - e))


def garzo_dufty(e, alpha, theta):
    """(shear, bulk) in kg/(m s) of the dimensional quantities, here with rho_p, sigma above."""
    g0 = chi_cs(alpha)
    c = sonine_c(e)
    scale = RHO_P * SIGMA * math.sqrt(theta)
    # kinetic part: eta0 eta_k*, eta0 = (5 sqrt(pi)/96) rho_p sigma sqrt(theta)
    collision_freq = g0 * (1 - (1 - e) ** 2 / 4) * (1 - c / 64)
    cooling = 5 / 12 * g0 * (1 - e * e) * (1 + 3 * c / 32)
    kinetic = 5 * math.sqrt(math.pi) / 96 * scale \
        * (1 - 2 / 5 * (1 + e) * (1 - 3 * e) * alpha * g0) / (collision_freq - cooling / 2)
    collisional = kinetic * 4 / 5 * (1 + e) * alpha * g0
    bulk = 4 / (3 * math.sqrt(math.pi)) * (1 + e) * (1 - c / 32) * alpha ** 2 * g0 * scale
    return kinetic + collisional + 3 / 5 * bulk, bulk


def lun(e, alpha, theta):
    g0 = chi_cs(alpha)
    eta = (1 + e) / 2
    mu_star = 5 * math.sqrt(math.pi) / 96 * RHO_P * SIGMA * math.sqrt(theta)
    shear = mu_star * ((1 + 8 / 5 * eta * alpha * g0) * (1 + 8 / 5 * eta * (3 * eta - 2) * alpha * g0)
                       / (eta * (2 - eta) * g0) + 768 / (25 * math.pi) * eta * alpha ** 2 * g0)
    bulk = 8 / (3 * math.sqrt(math.pi)) * eta * alpha ** 2 * g0 * RHO_P * SIGMA * math.sqrt(theta)
    return shear, bulk


def main():
    print("closure,restitution,n,T,shear,bulk")
    for name, f in [("garzo-dufty", garzo_dufty), ("lun", lun)]:
        for e in [1.0, 0.95, 0.87, 0.7, 0.5]:
            for n in [1e-6, 0.05, 0.3, 0.6, 0.9, 1.1]:
                for t in [0.01, 1.0, 37.5]:
                    alpha = math.pi / 6 * n
                    shear, bulk = f(e, alpha, t)
                    print(f"{name},{e},{n},{t},{shear:.17e},{bulk:.17e}")


if __name__ == "__main__":
    main()
