volScalarField rAU(1.0/UEqn.A());
surfaceScalarField rhorAUf("rhorAUf", fvc::interpolate(rho*rAU));
volVectorField HbyA(constrainHbyA(rAU*UEqn.H(), U, p));

if (pimple.nCorrPISO() <= 1)
{
    tUEqn.clear();
}

// The body force acts on the faces, where it balances the pressure gradient
// exactly in a resting stratified bed (as phig does in buoyantPimpleFoam).
const surfaceScalarField rhof("rhof", fvc::interpolate(rho));
const surfaceScalarField phig("phig", rhof*(bodyForce & mesh.Sf()));

// No ddtCorr flux-history term (rhoPimpleFoam has one): it carries the
// mismatch of face flux and cell velocity from step to step undamped, so
// that the answer at a fixed mesh never converged as the step shrinks
// (measured: first order at best, and drifting away at small steps).
surfaceScalarField phiHbyA
(
    "phiHbyA",
    rhof*fvc::flux(HbyA)
  + rhorAUf*phig
);

// Wall pressure gradients that make the wall mass flux vanish
constrainPressure(p, rho, U, phiHbyA, rhorAUf);

// rho(P) linearised about the latest P: with b > 0 its slope drho/dP is
// smaller than rho/P by (1 - b rho), and using rho/P there would let the
// density overshoot 1/b in a strong compression.
fvScalarMatrix pDDtEqn
(
    fvc::ddt(rho) + bed.drhodp(rho)*correction(fvm::ddt(p))
);

if (pimple.transonic())
{
    // The face density is carried by the convection of p, upwind-biased by
    // its scheme, which keeps it bounded through the shocks of the scene.
    const surfaceScalarField psif(fvc::interpolate(psi));
    surfaceScalarField phid("phid", (psif/rhof)*phiHbyA);

    // Walls carry no mass flux, which constrainPressure has already set;
    // a transonic part there would leak the change of the wall pressure.
    forAll(phid.boundaryField(), patchi)
    {
        if (!phid.boundaryField()[patchi].coupled())
        {
            phid.boundaryFieldRef()[patchi] = 0;
        }
    }

    phiHbyA -= fvc::interpolate(psi*p)/psif*phid;
    pDDtEqn += fvm::div(phid, p);
}
pDDtEqn += fvc::div(phiHbyA);

while (pimple.correctNonOrthogonal())
{
    fvScalarMatrix pEqn(pDDtEqn - fvm::laplacian(rhorAUf, p));

    pEqn.solve(mesh.solver(p.select(pimple.finalInnerIter())));

    if (pimple.finalNonOrthogonalIter())
    {
        phi = phiHbyA + pEqn.flux();
    }
}

U = HbyA + rAU*reconstruct(phig - fvc::snGrad(p)*mesh.magSf());
U.correctBoundaryConditions();
