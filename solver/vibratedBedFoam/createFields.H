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

// The form of the velocity equation (the header compares the two):
// pimple.dict() is fvSolution's PIMPLE, where numerics live.
enum class equationForm { velocity, momentum };
const Enum<equationForm> equationFormNames
({
    { equationForm::velocity, "velocity" },
    { equationForm::momentum, "momentum" },
});
const equationForm form = equationFormNames.getOrDefault
(
    "equationForm",
    pimple.dict(),
    equationForm::velocity
);
Info<< "Equation form: " << equationFormNames[form] << nl << endl;

// The enthalpy of the closure, de = dP/rho: the velocity form's pressure
// variable, with the boundary conditions of p.  Its values follow from rho;
// it is written for its wall gradients, which the first predictor of a
// restart takes from the step before, as the uninterrupted run does.
const bool velocityForm = form == equationForm::velocity;
volScalarField e
(
    IOobject
    (
        "e",
        runTime.timeName(),
        mesh,
        velocityForm ? IOobject::READ_IF_PRESENT : IOobject::NO_READ,
        velocityForm ? IOobject::AUTO_WRITE : IOobject::NO_WRITE
    ),
    mesh,
    dimensionedScalar(sqr(dimVelocity), Zero),
    p.boundaryField().types()
);
mesh.setFluxRequired(e.name());

// The velocity form's face velocities keep their own history with the
// coefficients of ddt(U) (eEqn.H): Euler, or backward.
const word ddtUScheme(mesh.ddtScheme("ddt(U)"));
if
(
    form == equationForm::velocity
 && ddtUScheme != "Euler" && ddtUScheme != "backward"
)
{
    FatalErrorInFunction
        << "equationForm velocity takes the time scheme Euler or backward,"
        << " not " << ddtUScheme << nl << exit(FatalError);
}
// Whether this step's ddt(U) takes two old levels: backward from its
// second step on, as the scheme itself decides (UEqn.H)
bool twoOldLevels = false;

bed.checkBounded(rho, U);
#include "closure.H"

#include "compressibleCreatePhi.H"

// The velocity form's face velocity flux, read back on a restart so that the
// first step's advection is upwinded as the uninterrupted run's was
surfaceScalarField phiv
(
    IOobject
    (
        "phiv",
        runTime.timeName(),
        mesh,
        IOobject::READ_IF_PRESENT,
        form == equationForm::velocity ? IOobject::AUTO_WRITE : IOobject::NO_WRITE
    ),
    fvc::flux(U)
);

if (form == equationForm::velocity)
{
    phiv.oldTime().writeOpt() = IOobject::AUTO_WRITE;
}

// Kinetic energy per unit mass, the velocity form's advected quantity.  A
// wall carries no flux of it: the wall cell would otherwise feel the whole
// K of its neighbour (a falling layer, K = w^2/2, pushed into the plate),
// while its enthalpy force, balanced on the wall face, counts only the
// interior face.
wordList advectionPatchTypes(mesh.boundary().size(), zeroGradientFvPatchScalarField::typeName);
forAll(mesh.boundary(), patchi)
{
    const word& patchType = mesh.boundary()[patchi].type();
    if (polyPatch::constraintType(patchType))
    {
        advectionPatchTypes[patchi] = patchType;  // cyclic, empty, processor
    }
}
volScalarField K
(
    IOobject("K", runTime.timeName(), mesh),
    mesh,
    dimensionedScalar(sqr(dimVelocity), Zero),
    advectionPatchTypes
);
K = 0.5*magSqr(U);
K.correctBoundaryConditions();

// The velocity whose curl the advection takes, with its cell values at the
// walls as K has them, so that grad(K) and U x curl(U) remain the two halves
// of (U.grad)U in a cell next to a no-slip wall; the wall's shear belongs
// to the viscous force.  With the wall's own velocity in the curl, the
// wall cells' advection was off by about w^2/h: at R = 1000 (16 x 16,
// no-slip) max|U| grew 2.4-fold in ten periods.
volVectorField Uadvected
(
    IOobject("Uadvected", runTime.timeName(), mesh),
    U,
    advectionPatchTypes
);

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
