"""The README's polymer program in Python: a Kremer-Grest chain of 20 beads in a thermal D3Q19
solvent, coupled by fluctuation-dissipation-correct friction, in Lennard-Jones units (the Rust
example examples/polymer_in_solvent.rs, step for step the same system)."""
import numpy as np
import lbmd


def polymer_in_solvent(steps):
    system = lbmd.System(lbmd.Scene(), beads=lbmd.Beads.kremer_grest_chain(20, 16.0, seed=1),
                         coupling=lbmd.FdtFriction(20.0, seed=2))
    system.run(10_000)  # 100 tau_LJ of equilibration
    rg2, kt = [], []
    def sample(s):
        x = s.unwrapped_positions
        rg2.append(((x - x.mean(axis=0)) ** 2).sum(axis=1).mean())
        kt.append(s.temperature())
    system.run_with(steps, 100, sample)  # a sample every tau_LJ
    block = lambda v: (np.mean(v), np.std(np.mean(np.array_split(v, 10), axis=1), ddof=1) / np.sqrt(10))
    return block(rg2), block(kt)


if __name__ == "__main__":
    (rg2, rg2_err), (kt, kt_err) = polymer_in_solvent(100_000)
    print(f"R_g^2 = {rg2:.3f} +- {rg2_err:.3f} sigma^2, bead kT = {kt:.4f} +- {kt_err:.4f} epsilon")
