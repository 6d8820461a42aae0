"""The engine layout of Chen, Hou et al. (2024), Fig. 1: node numbering, disks and supports.

The paper gives the topology (Sect. 2, Fig. 1): LP rotor nodes 1–20 with 3 rigid disks, HP
rotor nodes 21–35 with 8 rigid disks, inner casing nodes 36–44, outer casing nodes 45–71,
4 DOF per node (284 DOF), nine supports k_i, c_i, the LPT disk at node 19 and the inter-shaft
bearing joining the rear of the HP rotor to the LP shaft. It prints no dimensions (they are in
its Ref. [1]); the axial positions, sections, disk data and the support connectivity below are
reconstructions, documented in docs/models/dual_rotor.md, with every number a parameter of
:class:`~rotor_twin.models.dual_rotor.model.DualRotorParams`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rotor_twin.models.dual_rotor.fe import (
    CASING,
    DOF_PER_NODE,
    HP,
    LP,
    Assembly,
    Component,
    Disk,
    Section,
    Support,
    assemble,
)

# paper node numbers (1-based), Sect. 2 / Fig. 1
N_LP = 20
N_HP = 15
N_IC = 9
N_OC = 27
LP_FIRST, HP_FIRST, IC_FIRST, OC_FIRST = 1, 21, 36, 45
NODE_LPT = 19  # "LPT rotor disk (Node 19)", Sect. 4.2

# reconstructed axial positions [m] (not in the paper)
Z_LP = 0.1 * np.arange(N_LP)             # 0 .. 1.9
Z_HP = 0.6 + 0.05 * np.arange(N_HP)      # 0.6 .. 1.3
Z_IC = 0.5 + 0.1 * np.arange(N_IC)       # 0.5 .. 1.3
Z_OC = 0.1 * np.arange(N_OC)             # 0 .. 2.6

#: reconstructed disk nodes (paper numbering): LP fan, LP booster, LPT; 6 HPC + 2 HPT stages
LP_DISK_NODES = (2, 4, NODE_LPT)
HP_DISK_NODES = (22, 23, 24, 25, 26, 27, 33, 34)
#: reconstructed support connectivity (paper numbering, 0 = ground): name, node a, node b
SUPPORTS = (
    ("S1", 1, 45),    # LP fan bearing -> outer casing front
    ("S2", 6, 36),    # LP #2 bearing -> inner casing front
    ("S3", 21, 37),   # HP front bearing -> inner casing
    ("S4", 20, 64),   # LPT bearing -> outer casing rear
    ("S5", 36, 50),   # inner casing front -> outer casing (struts)
    ("S6", 44, 58),   # inner casing rear -> outer casing (struts)
    ("S7", 47, 0),    # outer casing front mount -> ground
    ("S8", 55, 0),    # outer casing mid mount -> ground
    ("S9", 65, 0),    # outer casing rear mount -> ground
)
#: inter-shaft bearing: LP node (inner race) and HP node (outer race), both at z = 1.3 m
IS_LP_NODE = 14
IS_HP_NODE = 35


@dataclass(frozen=True)
class DiskData:
    """Mass and inertias of one rigid disk (thin uniform disk of radius r: I_p = m r²/2)."""

    node: int
    m: float
    r: float

    @property
    def Ip(self) -> float:
        """Polar moment of inertia [kg m²]."""
        return 0.5 * self.m * self.r**2

    @property
    def Id(self) -> float:
        """Diametral moment of inertia [kg m²] (thin disk: I_p/2)."""
        return 0.25 * self.m * self.r**2


def build_assembly(P) -> Assembly:
    """Assemble the 284-DOF linear model (without the inter-shaft bearing) from parameters ``P``."""
    mat = dict(E=P.E, rho=P.rho, nu=P.nu)
    comps = [
        Component("LP", LP, Z_LP, Section(P.D_LP, P.d_LP, **mat)),
        Component("HP", HP, Z_HP, Section(P.D_HP, P.d_HP, **mat)),
        Component("inner_casing", CASING, Z_IC,
                  Section(P.D_ic, P.D_ic - 2 * P.t_ic, E=P.E_casing, rho=P.rho_casing, nu=P.nu)),
        Component("outer_casing", CASING, Z_OC,
                  Section(P.D_oc, P.D_oc - 2 * P.t_oc, E=P.E_casing, rho=P.rho_casing, nu=P.nu)),
    ]
    disks = []
    for name, dd in disk_table(P):
        disks.append(Disk(node=dd.node - 1, m=dd.m, Id=dd.Id, Ip=dd.Ip, name=name))
    sups = []
    for i, (name, a, b) in enumerate(SUPPORTS):
        k = getattr(P, f"k{i + 1}")
        c = getattr(P, f"c{i + 1}")
        sups.append(Support(name=name, a=a - 1, b=b - 1 if b > 0 else -1, k=k, c=c))
    return assemble(comps, disks, sups, beta_struct=P.beta_s, timoshenko=P.timoshenko)


def disk_table(P) -> list[tuple[str, DiskData]]:
    """(name, DiskData) of the 3 LP and 8 HP disks from the parameters."""
    out = [("fan", DiskData(LP_DISK_NODES[0], P.m_fan, P.r_fan)),
           ("booster", DiskData(LP_DISK_NODES[1], P.m_lpc, P.r_lpc)),
           ("LPT", DiskData(LP_DISK_NODES[2], P.m_lpt, P.r_lpt))]
    for i, node in enumerate(HP_DISK_NODES[:6]):
        out.append((f"HPC{i + 1}", DiskData(node, P.m_hpc, P.r_hpc)))
    for i, node in enumerate(HP_DISK_NODES[6:]):
        out.append((f"HPT{i + 1}", DiskData(node, P.m_hpt, P.r_hpt)))
    return out


def rotor_xy_dofs() -> np.ndarray:
    """(N_LP + N_HP, 2): the x and y DOF indices of every LP and HP rotor node (0-based)."""
    nodes = np.arange(N_LP + N_HP)
    return np.stack([DOF_PER_NODE * nodes, DOF_PER_NODE * nodes + 1], 1)
