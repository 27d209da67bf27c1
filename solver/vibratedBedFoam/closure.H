// Pressure and compressibility from the conserved density.  Assignment sets
// the wall values without evaluating them: the fixedFluxPressure gradients
// come from constrainPressure in pEqn.H.
p = bed.p(rho);
psi = bed.psi(rho);
