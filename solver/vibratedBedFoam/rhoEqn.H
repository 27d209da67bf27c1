// Continuity with the latest mass flux; walls carry no flux, so the total
// mass changes only by round-off.
solve(fvm::ddt(rho) + fvc::div(phi));
rho.correctBoundaryConditions();
