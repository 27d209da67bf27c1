/*---------------------------------------------------------------------------*\
    vibratedBed: closure, viscosity and body force of the vibrated-bed model
\*---------------------------------------------------------------------------*/

#include "vibratedBed.H"
#include "fvMatrices.H"
#include "fvcGrad.H"
#include "fvcDiv.H"
#include "fvmLaplacian.H"
#include "mathematicalConstants.H"

// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::vibratedBed::vibratedBed(const fvMesh& mesh)
:
    mesh_(mesh),
    dict_
    (
        IOobject
        (
            "granularProperties",
            mesh.time().constant(),
            mesh,
            IOobject::MUST_READ,
            IOobject::NO_WRITE
        )
    ),
    T_("T", sqr(dimVelocity), dict_),
    b_("b", dimVolume/dimMass, dict_),
    nu_("nu", dimViscosity, dict_),
    chi_(dict_.get<scalar>("chi")),
    g_("g", dimAcceleration, dict_),
    omega_("omega", inv(dimTime), dict_),
    drive_(Function1<scalar>::New("drive", dict_)),
    plateContact_(dict_.getOrDefault("plateContact", false)),
    drivePeak_(0),
    speedBoundFactor_(dict_.getOrDefault<scalar>("speedBoundFactor", 10)),
    blockState_
    (
        IOobject
        (
            "plateContact",
            mesh.time().timeName(),
            "uniform",
            mesh,
            IOobject::READ_IF_PRESENT,
            plateContact_ ? IOobject::AUTO_WRITE : IOobject::NO_WRITE
        )
    ),
    resting_(blockState_.getOrDefault("resting", true)),
    gap_(blockState_.getOrDefault<scalar>("gap", 0)),
    gapRate_(blockState_.getOrDefault<scalar>("gapRate", 0))
{
    // Each parameter must lie where the model is defined; name the one that
    // does not, with its allowed range.
    auto require = [this](bool ok, const word& name, const char* range)
    {
        if (!ok)
        {
            FatalIOErrorInFunction(dict_)
                << "parameter " << name << " = " << dict_.lookup(name)
                << " is out of range: allowed " << range << nl
                << exit(FatalIOError);
        }
    };
    require(T_.value() > 0, "T", "T > 0");
    require(b_.value() >= 0, "b", "b >= 0");
    require(nu_.value() > 0, "nu", "nu = 1/R > 0");
    require(chi_ >= 0, "chi", "chi >= 0");
    require(g_.value() >= 0, "g", "g >= 0");
    require(omega_.value() > 0, "omega", "omega > 0");
    require(speedBoundFactor_ > 1, "speedBoundFactor", "speedBoundFactor > 1");

    // Gamma is the drive's peak over one period in units of g, whatever
    // Function1 the drive is; it is negative for a drive in antiphase to
    // sin(omega t), whose sine part is below minus half its peak (the
    // template's sine with a negative amplitude: the drive half a period later).
    const scalar period = constant::mathematical::twoPi/omega_.value();
    const label nSamples = 720;
    scalar sinePart = 0;
    for (label i = 0; i < nSamples; ++i)
    {
        const scalar t = period*i/nSamples;
        const scalar a = drive_->value(t);
        drivePeak_ = max(drivePeak_, mag(a));
        sinePart += a*sin(omega_.value()*t);
    }
    if (g_.value() > 0)
    {
        // The same range as pyanalysis' caseParameters table (GAMMA_LIMIT):
        // at 1e100 the drive's speeds overflow in the linear solvers.
        const bool antiphase = 2*sinePart/nSamples < -0.5*drivePeak_;
        const scalar Gamma = (antiphase ? -1 : 1)*drivePeak_/g_.value();
        auto requireGamma = [&](bool ok, const char* range)
        {
            if (!ok)
            {
                FatalIOErrorInFunction(dict_)
                    << "parameter Gamma = " << Gamma << " (the drive's peak over g)"
                    << " is out of range: allowed " << range << nl
                    << exit(FatalIOError);
            }
        };
        requireGamma(Gamma >= 0, "Gamma >= 0, the drive in phase with sin(omega t)");
        requireGamma(Gamma <= 1000, "Gamma <= 1000");
    }

    Info<< "Granular bed: T = " << T_.value() << ", b = " << b_.value()
        << (idealGas() ? " (ideal-gas closure)" : "")
        << ", nu = " << nu_.value() << ", chi = " << chi_
        << (chi_ == 0 ? " (no bulk term)" : "")
        << ", g = " << g_.value() << ", omega = " << omega_.value()
        << ", plate contact " << (plateContact_ ? "on" : "off") << nl;

    logDimensionlessGroups();
}


// * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * * //

void Foam::vibratedBed::logDimensionlessGroups() const
{
    // Units of the paper: time 1/omega, length g/omega^2, velocity g/omega.
    const scalar w = omega_.value();
    const scalar g = g_.value();
    if (g == 0)
    {
        Info<< "No gravity: the paper's dimensionless groups are undefined"
            << nl << endl;
        return;
    }
    const vector span = mesh_.bounds().span();
    const scalar lengthUnit = g/sqr(w);

    Info<< "Dimensionless groups (units g/omega^2, 1/omega):"
        << " Gamma = " << drivePeak_/g
        << ", L = " << span.x()/lengthUnit
        << ", H = " << span.z()/lengthUnit
        << ", R = " << sqr(g)/(pow3(w)*nu_.value())
        << ", T = " << T_.value()*sqr(w/g) << nl << endl;
}


Foam::scalar Foam::vibratedBed::modelSpeed(const scalar rhoMax) const
{
    const scalar soundSpeed = sqrt(T_.value())/(1 - b_.value()*rhoMax);
    const scalar plateSpeed = drivePeak_/omega_.value();
    const scalar fallSpeed = sqrt(2*g_.value()*mesh_.bounds().span().z());

    return soundSpeed + plateSpeed + fallSpeed;
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::tmp<Foam::volScalarField>
Foam::vibratedBed::p(const volScalarField& rho) const
{
    if (idealGas())
    {
        return T_*rho;
    }
    return T_*rho/(1 - b_*rho);
}


Foam::tmp<Foam::volScalarField>
Foam::vibratedBed::psi(const volScalarField& rho) const
{
    return (1 - b_*rho)/T_;
}


Foam::tmp<Foam::volScalarField>
Foam::vibratedBed::drhodp(const volScalarField& rho) const
{
    return sqr(1 - b_*rho)/T_;
}


Foam::tmp<Foam::volScalarField>
Foam::vibratedBed::e(const volScalarField& rho) const
{
    // The logarithm takes a density in the units of rho; the enthalpy's
    // constant is free, since only its gradient acts.
    const dimensionedScalar unitDensity("unitDensity", rho.dimensions(), 1);

    if (idealGas())
    {
        return T_*log(rho/unitDensity);
    }
    const volScalarField packing(b_*rho);
    return T_*(log(rho/(unitDensity*(1 - packing))) + packing/(1 - packing));
}


Foam::tmp<Foam::volScalarField>
Foam::vibratedBed::drhode(const volScalarField& rho) const
{
    return rho*sqr(1 - b_*rho)/T_;
}


Foam::tmp<Foam::volScalarField>
Foam::vibratedBed::c(const volScalarField& rho) const
{
    return sqrt(T_)/(1 - b_*rho);
}


Foam::tmp<Foam::fvVectorMatrix>
Foam::vibratedBed::viscousForce(volVectorField& U) const
{
    tmp<fvVectorMatrix> tforce(fvm::laplacian(nu_, U));

    if (chi_ != 0)
    {
        tforce.ref() += chi_*nu_*fvc::grad(fvc::div(U));
    }

    return tforce;
}


Foam::dimensionedVector Foam::vibratedBed::bodyForce()
{
    const Time& runTime = mesh_.time();
    const scalar a = drive_->value(runTime.value()) - g_.value();

    if (plateContact_)
    {
        // A completely inelastic block: it leaves the plate when the box
        // frame pulls it upwards and rests from the moment its gap closes.
        // While the bed rests the plate holds it: its acceleration is zero.
        const scalar dt = runTime.deltaTValue();
        scalar aOld = drive_->value(runTime.value() - dt) - g_.value();
        if (resting_ && a > 0)
        {
            resting_ = false;
            aOld = 0;
            Info<< "Plate contact: the bed leaves the plate at t = "
                << runTime.value() << endl;
        }
        if (!resting_)
        {
            // Trapezoidal steps: exact while the acceleration is linear in t
            const scalar gapRateOld = gapRate_;
            gapRate_ += 0.5*(aOld + a)*dt;
            gap_ += 0.5*(gapRateOld + gapRate_)*dt;

            if (gap_ <= 0)
            {
                Info<< "Plate contact: the bed lands at t = "
                    << runTime.value() << endl;
                resting_ = true;
                gap_ = 0;
                gapRate_ = 0;
            }
        }
        blockState_.set("resting", resting_);
        blockState_.set("gap", gap_);
        blockState_.set("gapRate", gapRate_);
        if (resting_)
        {
            return dimensionedVector("bodyForce", dimAcceleration, Zero);
        }
    }

    return dimensionedVector("bodyForce", dimAcceleration, vector(0, 0, a));
}


void Foam::vibratedBed::checkBounded
(
    const volScalarField& rho,
    const volVectorField& U
) const
{
    const scalar b = b_.value();

    forAll(rho, celli)
    {
        const scalar r = rho[celli];
        const bool finite = std::isfinite(r) && std::isfinite(mag(U[celli]));

        if (!finite || r <= 0 || b*r >= 1)
        {
            const char* why =
                !finite ? "a value is not finite (the run diverged)"
              : r <= 0 ? "rho <= 0"
              : "b rho >= 1, where the pressure P = T rho/(1 - b rho) diverges";

            FatalErrorInFunction
                << "stopping at time " << mesh_.time().timeName() << ": "
                << why << nl
                << "    field rho = " << r << ", U = " << U[celli];
            if (!idealGas())
            {
                FatalError<< ", b rho = " << b*r;
            }
            FatalError
                << nl << "    in cell " << celli << " at " << mesh_.C()[celli];
            if (Pstream::parRun())
            {
                FatalError<< " on processor " << Pstream::myProcNo();
            }
            FatalError<< nl << exit(FatalError);
        }
    }

    // No grain of this model outruns sound, the plate and a fall through the
    // box together by an order of magnitude (the scenes reach Mach 2): a
    // faster one is a run away, to be named before it empties a cell.
    const scalar speedBound =
        speedBoundFactor_*modelSpeed(gMax(rho.primitiveField()));
    const scalar speed = gMax(mag(U.primitiveField())());
    if (speed > speedBound)
    {
        stopDyingRun
        (
            rho,
            U,
            "a speed |U| = " + Foam::name(speed) + " exceeds "
          + Foam::name(speedBoundFactor_) + " times the model's fastest"
            " speed (sound + plate + fall through the box) = "
          + Foam::name(speedBound)
        );
    }
}


void Foam::vibratedBed::stopDyingRun
(
    const volScalarField& rho,
    const volVectorField& U,
    const string& reason
) const
{
    const label emptiest = findMin(rho.primitiveField());
    const label fastest = findMax(mag(U.primitiveField())());

    FatalErrorInFunction
        << "stopping at time " << mesh_.time().timeName()
        << ": the run is dying: " << reason.c_str() << nl
        << "    smallest rho = " << rho[emptiest] << " in cell " << emptiest
        << " at " << mesh_.C()[emptiest] << nl
        << "    largest |U| = " << mag(U[fastest]) << " in cell " << fastest
        << " at " << mesh_.C()[fastest];
    if (Pstream::parRun())
    {
        FatalError<< " on processor " << Pstream::myProcNo();
    }
    FatalError<< nl << exit(FatalError);
}


// ************************************************************************* //
