// The enthalpy equation: continuity with the face velocity of the velocity
// equation, whose pressure force is grad(e) (de = dP/rho), solved for e
// with rho linearised about the latest enthalpy, drho = (drho/de) de.
volScalarField rAU(1.0/UEqn.A());
surfaceScalarField rAUf("rAUf", fvc::interpolate(rAU));
volVectorField HbyA(constrainHbyA(rAU*UEqn.H(), U, e));

if (pimple.nCorrPISO() <= 1)
{
    tUEqn.clear();
}

// The face density of the mass flux, harmonic by default (massFlux(rho)):
// second order, and never above twice the thinner cell's, which keeps a
// dilute layer from being emptied by its dense neighbour.  Body force and
// enthalpy gradient share it, so that a resting bed in the discrete
// balance snGrad(e) = g.n carries no flux.
const surfaceScalarField rhof("rhof", fvc::interpolate(rho, "massFlux(rho)"));
const surfaceScalarField rhorAUf("rhorAUf", rhof*rAUf);
const surfaceScalarField phivg("phivg", rAUf*(bodyForce & mesh.Sf()));
// The face velocity keeps its own history, as the staggered velocity of the
// model's 1D scheme does: the cell history that HbyA interpolates to the
// faces is replaced by the faces' own.  Rebuilt from the cell velocities
// at every step, a face velocity lets the cells behind a captured shock
// ring: at Gamma = 2 the landing layer peaked at 1.42 times the resolved
// density at 64 cells; with its history, and the cell velocities taken
// from the faces (below), at 1.005.
surfaceScalarField faceHistory("faceHistory", phiv.oldTime() - fvc::flux(U.oldTime()));
if (ddtUScheme == "backward")
{
    // Asked for from the first step on, so that the second old level holds
    // the step before the last when backward first takes it (made at that
    // step, it would be a copy of the last, a first-order error)
    phiv.oldTime().oldTime();
}
if (twoOldLevels)
{
    const scalar dt = runTime.deltaTValue();
    const scalar dt0 = runTime.deltaT0Value();
    const scalar c00 = dt*dt/(dt0*(dt + dt0));
    const scalar c0 = 1 + dt/(dt + dt0) + c00;
    faceHistory = c0*faceHistory
      - c00*(phiv.oldTime().oldTime() - fvc::flux(U.oldTime().oldTime()));
}
// Walls: the face velocity is the wall's, set by constrainPressure below.
forAll(faceHistory.boundaryField(), patchi)
{
    if (!faceHistory.boundaryField()[patchi].coupled())
    {
        faceHistory.boundaryFieldRef()[patchi] = 0;
    }
}
const surfaceScalarField phivHbyA
(
    "phivHbyA",
    fvc::flux(HbyA) + rAUf*faceHistory/runTime.deltaT()
);

surfaceScalarField phiHbyA("phiHbyA", rhof*(phivHbyA + phivg));

// Wall enthalpy gradients that make the wall mass flux vanish
constrainPressure(e, rho, U, phiHbyA, rhorAUf);

fvScalarMatrix eDDtEqn
(
    fvc::ddt(rho) + bed.drhode(rho)*correction(fvm::ddt(e))
);

if (pimple.transonic())
{
    // The advected mass takes an upwind-biased face density (div(phid,e)),
    // bounded through the shocks; its change with e is implicit.
    surfaceScalarField phid("phid", fvc::interpolate(bed.drhode(rho))*phivHbyA);

    // Walls carry no mass flux, which constrainPressure has already set.
    forAll(phid.boundaryField(), patchi)
    {
        if (!phid.boundaryField()[patchi].coupled())
        {
            phid.boundaryFieldRef()[patchi] = 0;
        }
    }

    phiHbyA +=
        fvc::flux(phivHbyA, rho, "div(phid,e)") - rhof*phivHbyA
      - fvc::flux(phid, e, "div(phid,e)");
    eDDtEqn += fvm::div(phid, e, "div(phid,e)");
}
eDDtEqn += fvc::div(phiHbyA);

while (pimple.correctNonOrthogonal())
{
    fvScalarMatrix eEqn(eDDtEqn - fvm::laplacian(rhorAUf, e));

    eEqn.solve(mesh.solver(e.select(pimple.finalInnerIter())));

    if (pimple.finalNonOrthogonalIter())
    {
        phi = phiHbyA + eEqn.flux();
    }
}

const surfaceScalarField enthalpyForce(fvc::snGrad(e)*mesh.magSf());
phiv = phivHbyA + phivg - rAUf*enthalpyForce;

// The face velocity is the one velocity: the cells take theirs from it.  A
// cell velocity of its own (HbyA + rAU reconstruct(forces)) leaves the
// difference of face and cell velocities to itself: with the faces'
// history it grew between slip walls (multiplier 1.23 at 32 x 32, Gamma =
// 1.6, where the PDE has 0.75), and without it the landing shock rang.
U = reconstruct(phiv);
U.correctBoundaryConditions();
