# Which real parts render the thesis's steering feel, and at what cost, mass and energy?
#
# The 12 thesis runs (ISO 3888-1 double lane change at 48 and 64 km/h, highway lane change at
# 97 km/h) against the thesis's own parts plus real motors and semi-active brakes from public
# datasheets (catalogs/real-motors.csv, catalogs/real-parts.yaml; each entry names its
# datasheet in `source`) and a series of generic torsion-spring rates.  Every cost
# in the real-parts catalogue is an estimate, and so are most motor masses (see each entry's
# notes).  The constraint pi_nm2 <= 0.01 asks for the feel to within 0.1 N*m RMS; the optimal
# allocation aims at 1e-3 N*m2 (0.03 N*m RMS) and is judged by its energy.  Motors must also keep
# their continuous (RMS), peak and voltage ratings on every trace.
#
# Motors: the thesis's three Moog BN34 and the two real motors that can meet the constraint with
# (nearly) every spring and brake.  13 of real-motors.csv provably cannot meet it at all:
# with any spring and brake, a motor held to an RMS torque c leaves at least (||r*|| - c)^2 of
# PI on a trace, where ||r*|| is the RMS of the demand the best passive share leaves over
# (docs/vendor-catalogs.md s6-7; tests/test_real_parts.py re-checks the bound).  The
# Magmotor C33-D-400FX passes the bound with only 6 of its 72 spring/brake options; its other
# designs are slow to evaluate (below), and each of the 6 feasible ones is dominated by the
# AK80-6 with the same spring and brake.  Add it back to see that (503 designs, about 8 min,
# the same front).  `motors: all` gives the same front as well, but takes hours: a design whose
# budget is out of reach under its motor's RMS limit is solved by the CasADi NLP, 10-30 s of CPU
# each, and every design of the 13 is out of reach.
#
#   sbwopt pareto studies/real-parts.yaml --workers 2      # results in out/real-parts/
#
# 9 spring options x 8 brake options x 6 motor options - 1 = 431 designs, about 25 s on 2
# workers.  Result: docs/vendor-catalogs.md s7.
name: real-parts
problems: [../problems/thesis/*.csv]
catalogs: [../catalogs/thesis.yaml, ../catalogs/real-parts.yaml, ../catalogs/real-motors.csv]
design_space:
  springs: all
  brakes: all
  motors: [BN34-25EN-01LH, BN34-35EN-01LH, BN34-45EN-01LH,
           tmotor-AK80-6-output, magmotor-C40-A-400FX]
allocation: {strategy: optimal, pi_max_nm2: 1.0e-3}
objectives: [cost_usd, mass_kg, energy_j, pi_nm2]
constraints:
  pi_nm2: {max: 0.01}
search: {method: exhaustive}
output: ../out/real-parts
