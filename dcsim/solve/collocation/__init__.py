"""Direct collocation (Radau IIA) of the very same frozen DAE that IDAS integrates, in casadi.Opti with IPOPT.

    col = Collocation.from_model(model, t_end=2.0, free=["acc.V0"])   # or Collocation(dae, t_grid, inputs, params)
    col.steady_start()                                        # equilibrium start for the design IPOPT chooses
    col.add_path_bounds("acc.p", lower=15e5, upper=30e5)      # at every collocation point
    col.minimize(col.param("acc.V0"), scale=1e-3)             # or col.energy("shaft.P_in_shaft_in"), col.integral(..)
    res = col.solve()
    res["cyl.pA"], res.params, res.iterations, res.n_var, res.energy
    sol, dev = col.resimulate(res)                            # always check an optimum with IDAS
    mesh_check(model.dae, sol, dt=col.h[0])["text"]           # and that the mesh resolves its resonances

Modules by job: tableau (the Radau IIA scheme), transcription (Collocation: Opti, variables, constraints),
warm_start (initial guess, row scaling), ipopt (the solver call, the result), result (CollocationResult, read like
an IDAS Solution), mesh (mesh_check: does the step resolve the linearised DAE's oscillatory modes).
"""
from dcsim.solve.collocation.ipopt import DEFAULT_IPOPT
from dcsim.solve.collocation.mesh import mesh_check, reduced_jacobian
from dcsim.solve.collocation.result import CollocationResult
from dcsim.solve.collocation.tableau import RadauTableau, radau_tableau
from dcsim.solve.collocation.transcription import Collocation

__all__ = ["Collocation", "CollocationResult", "DEFAULT_IPOPT", "RadauTableau", "mesh_check", "radau_tableau",
           "reduced_jacobian"]
