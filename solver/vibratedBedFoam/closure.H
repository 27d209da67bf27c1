// Pressure, compressibility and enthalpy from the conserved density.
// Assignment sets the wall values without evaluating them: the
// fixedFluxPressure gradients come from constrainPressure in pEqn.H or eEqn.H.
p = bed.p(rho);
psi = bed.psi(rho);
e = bed.e(rho);
