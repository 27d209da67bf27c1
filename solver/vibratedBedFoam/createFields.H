Info<< "Reading field rho\n" << endl;
volScalarField rho
(
    IOobject
    (
        "rho",
        runTime.timeName(),
        mesh,
        IOobject::MUST_READ,
        IOobject::AUTO_WRITE
    ),
    mesh
);

Info<< "Reading field U\n" << endl;
volVectorField U
(
    IOobject
    (
        "U",
        runTime.timeName(),
        mesh,
        IOobject::MUST_READ,
        IOobject::AUTO_WRITE
    ),
    mesh
);

vibratedBed bed(mesh);

// The file gives p its boundary conditions; its values follow from rho.
Info<< "Reading field p\n" << endl;
volScalarField p
(
    IOobject
    (
        "p",
        runTime.timeName(),
        mesh,
        IOobject::MUST_READ,
        IOobject::AUTO_WRITE
    ),
    mesh
);
mesh.setFluxRequired(p.name());

// fvc::reconstruct with its mesh-only tensor inverted once
const fluxReconstruction reconstruct(mesh);

volScalarField psi("psi", bed.psi(rho));

bed.checkBounded(rho, U);
#include "closure.H"

#include "compressibleCreatePhi.H"

// A two-level time scheme (backward) needs the previous time level too:
// written with every time, it lets a restart continue with the same scheme
// instead of a first step whose old-old level is a copy of the old one.
rho.oldTime().writeOpt() = IOobject::AUTO_WRITE;
U.oldTime().writeOpt() = IOobject::AUTO_WRITE;
phi.oldTime().writeOpt() = IOobject::AUTO_WRITE;

// Mass-flux density, for the period-averaged mass flux of the function
// objects: the honest measure of the mean flow in a compressible response.
// Its cell-centred mean is 8-9% divergent at 64 x 64 (fvc::reconstruct(phi)
// is no better); the averaged face flux phiMean is exactly conservative.
volVectorField rhoU
(
    IOobject
    (
        "rhoU",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::NO_WRITE
    ),
    rho*U
);
