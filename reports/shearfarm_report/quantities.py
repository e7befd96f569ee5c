"""The measured quantities the report tabulates and plots, named as in the paper (Sec. 2.1)."""
from dataclasses import dataclass


@dataclass(frozen=True)
class Quantity:
    key: str            # column in the query / view
    err: str | None     # its standard-error column; None when the schema stores none
    query: str          # reports/queries/<query>.sql that selects it
    name: str           # plain text / Markdown
    tex: str            # LaTeX math, also the matplotlib axis label
    meaning: str        # one line for the table title


ETA_STAR = Quantity("eta_star", "eta_star_err", "viscosity", "η_r*", r"$\eta_r^*$",
                    "relative complex viscosity η* / η0")
ETA_PRIME = Quantity("eta_prime", "eta_prime_err", "viscosity", "η'", r"$\eta_r'$",
                     "dynamic (viscous) part η' / η0")
ETA_DPRIME = Quantity("eta_dprime", "eta_dprime_err", "viscosity", "η''", r"$\eta_r''$",
                      "elastic part η'' / η0")
ETA_STAR_HYDRO = Quantity("eta_star_hydro", "eta_star_hydro_err", "viscosity_budget",
                          "η*_hydro", r"$\eta^*_{r,\mathrm{hydro}}$",
                          "hydrodynamic (drag + lubrication) part of η* / η0")
ETA_STAR_CONTACT = Quantity("eta_star_contact", "eta_star_contact_err", "viscosity_budget",
                            "η*_contact", r"$\eta^*_{r,\mathrm{contact}}$",
                            "contact part of η* / η0")
N1 = Quantity("N1", "N1_err", "normal_stresses", "N1", r"$N_1/\eta_0\dot\gamma$",
              "first normal stress difference N1 / (η0 γ̇)")
N2 = Quantity("N2", "N2_err", "normal_stresses", "N2", r"$N_2/\eta_0\dot\gamma$",
              "second normal stress difference N2 / (η0 γ̇)")
Z = Quantity("Z", "Z_err", "coordination", "Z", r"$Z$", "coordination number Z")
D_EFF = Quantity("D_eff", "D_eff_err", "diffusivity", "D_eff", r"$D_\mathrm{eff}$",
                 "effective diffusivity D_eff (MSD = 6 D_eff γ_t, lengths in d = 2a1)")
MSD_SLOPE = Quantity("msd_slope", None, "diffusivity", "MSD slope",
                     r"$\mathrm{d}\ln\langle\Delta r^2\rangle/\mathrm{d}\ln\gamma_t$",
                     "log-log slope of the MSD against strain (1: diffusive)")

# Order of the tables in the report.
TABLED = (ETA_STAR, ETA_PRIME, ETA_DPRIME, ETA_STAR_HYDRO, ETA_STAR_CONTACT, N1, N2, Z,
          D_EFF, MSD_SLOPE)
