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
    resting_(true),
    gap_(0),
    gapRate_(0)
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
    const scalar period = constant::mathematical::twoPi/w;

    // Gamma is the drive's peak over one period in units of g, whatever
    // Function1 the drive is.
    const label nSamples = 720;
    scalar peak = 0;
    for (label i = 0; i < nSamples; ++i)
    {
        peak = max(peak, mag(drive_->value(period*i/nSamples)));
    }

    const vector span = mesh_.bounds().span();
    const scalar lengthUnit = g/sqr(w);

    Info<< "Dimensionless groups (units g/omega^2, 1/omega):"
        << " Gamma = " << peak/g
        << ", L = " << span.x()/lengthUnit
        << ", H = " << span.z()/lengthUnit
        << ", R = " << sqr(g)/(pow3(w)*nu_.value())
        << ", T = " << T_.value()*sqr(w/g) << nl << endl;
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
}


// ************************************************************************* //
