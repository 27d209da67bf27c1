/*---------------------------------------------------------------------------*\
Class
    Foam::vibratedBed

Description
    The granular medium of the vibrated-bed model: its pressure closure, its
    viscosity, and the body force of the vibrated box.

    Read from constant/granularProperties:
    \verbatim
        T        [0 2 -2 0 0 0 0]  10;   // granular temperature (constant)
        b        [-1 3 0 0 0 0 0]  0;    // excluded volume; b = 0: ideal gas
        nu       [0 2 -1 0 0 0 0]  0.1;  // kinematic viscosity, 1/R
        chi      0;                      // bulk-viscosity ratio
        g        [0 1 -2 0 0 0 0]  1;    // gravity, along -z
        omega    [0 0 -1 0 0 0 0]  1;    // drive angular frequency (log only)
        drive    { type sine; ... }      // plate acceleration, a Function1
        plateContact  false;             // the paper's Lagrange multiplier
        speedBoundFactor 10;             // optional: see checkBounded
    \endverbatim

    The body force per unit mass along z, in the frame of the box, is
    drive(t) - g - lambda, with lambda = drive - g while the bed rests on the
    plate.  Whether it rests is decided by a completely inelastic block on
    the plate: it leaves when drive > g and lands when its gap closes.

    Dimensionless input is g = omega = 1; physical input is the same
    equations in SI units, and the dimensionless groups are logged.

SourceFiles
    vibratedBed.C

\*---------------------------------------------------------------------------*/

#ifndef vibratedBed_H
#define vibratedBed_H

#include "fvMesh.H"
#include "volFields.H"
#include "fvMatricesFwd.H"
#include "Function1.H"

namespace Foam
{

class vibratedBed
{
    // Private data

        const fvMesh& mesh_;

        IOdictionary dict_;

        //- Granular temperature
        dimensionedScalar T_;

        //- Excluded volume per unit mass
        dimensionedScalar b_;

        //- Kinematic viscosity, 1/R in the paper's units
        dimensionedScalar nu_;

        //- Bulk-viscosity ratio
        scalar chi_;

        //- Gravity
        dimensionedScalar g_;

        //- Drive angular frequency, for the dimensionless groups
        dimensionedScalar omega_;

        //- Acceleration of the plate, felt in the box frame, [m/s^2]
        autoPtr<Function1<scalar>> drive_;

        //- Cancel the body force while the bed rests on the plate
        bool plateContact_;

        //- Peak of the drive over a period, [m/s^2]
        scalar drivePeak_;

        //- Largest speed, in units of the fastest speed of the model
        scalar speedBoundFactor_;

        //- State of the bouncing block (plateContact only), written with
        //  every time to <time>/uniform/plateContact and read back on a
        //  restart, so that a block in flight goes on flying
        IOdictionary blockState_;
        bool resting_;
        scalar gap_;
        scalar gapRate_;


    // Private Member Functions

        //- Log Gamma, L, H, R and T in the paper's units
        void logDimensionlessGroups() const;

        //- Fastest speed of the model: sound at the densest cell, the
        //  plate, and a fall through the box
        scalar modelSpeed(const scalar rhoMax) const;


public:

    // Constructors

        //- Read constant/granularProperties
        explicit vibratedBed(const fvMesh& mesh);


    // Member Functions

        //- Kinematic viscosity
        const dimensionedScalar& nu() const { return nu_; }

        //- True for the ideal-gas closure, b = 0
        bool idealGas() const { return b_.value() == 0; }

        //- Pressure, P = T rho/(1 - b rho)
        tmp<volScalarField> p(const volScalarField& rho) const;

        //- Compressibility rho/P = (1 - b rho)/T, so that rho = psi P
        tmp<volScalarField> psi(const volScalarField& rho) const;

        //- Its derivative drho/dP = (1 - b rho)^2/T, which linearises the
        //  closure about the latest pressure
        tmp<volScalarField> drhodp(const volScalarField& rho) const;

        //- Enthalpy of the closure, de = dP/rho:
        //  e = T [ln(rho/(1 - b rho)) + b rho/(1 - b rho)], T ln(rho) for b = 0
        tmp<volScalarField> e(const volScalarField& rho) const;

        //- Its inverse slope drho/de = rho (1 - b rho)^2/T, which linearises
        //  the closure about the latest enthalpy
        tmp<volScalarField> drhode(const volScalarField& rho) const;

        //- Sound speed, sqrt(dP/drho) = sqrt(T)/(1 - b rho)
        tmp<volScalarField> c(const volScalarField& rho) const;

        //- Viscous force per unit mass, nu [lap(U) + chi grad(div(U))]
        tmp<fvVectorMatrix> viscousForce(volVectorField& U) const;

        //- Advance the block over the time step just begun and return the
        //  body force per unit mass at the new time
        dimensionedVector bodyForce();

        //- Stop the run if rho <= 0, b rho >= 1, a value is not finite, or
        //  a speed exceeds speedBoundFactor times the model's fastest speed
        void checkBounded
        (
            const volScalarField& rho,
            const volVectorField& U
        ) const;

        //- Stop a run that is dying for the given reason, naming the
        //  emptiest and the fastest cell
        void stopDyingRun
        (
            const volScalarField& rho,
            const volVectorField& U,
            const string& reason
        ) const;
};

} // End namespace Foam

#endif

// ************************************************************************* //
