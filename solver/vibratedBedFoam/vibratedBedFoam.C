/*---------------------------------------------------------------------------*\
Application
    vibratedBedFoam

Group
    grpCompressibleSolvers

Description
    Transient solver for the hydrodynamic model of granular convection in a
    vertically vibrated bed (Hayakawa, Yue and Hong, PRL 75, 2328, 1995),
    in the frame of the box:

        d(rho)/dt + div(rho U) = 0

        d(rho U)/dt + div(rho U U)
            = rho (drive(t) - g - lambda) z
            - grad(P)
            + rho nu [lap(U) + chi grad(div(U))]

        P = T rho/(1 - b rho),   T constant

    with drive(t) = Gamma g sin(omega t) by default (any Function1), nu = 1/R,
    and lambda = drive - g while the bed rests on the plate (plateContact),
    else 0.  There is no energy equation: the granular temperature is fixed.

    Two forms of the velocity equation (equationForm in fvSolution's PIMPLE):

    velocity (the default): the equation per unit mass, as the paper writes
    it,

        dU/dt + grad(|U|^2/2) - U x curl(U)
            = (drive(t) - g - lambda) z - grad(e) + nu [lap(U) + chi grad(div(U))]

    with e the closure's enthalpy (de = dP/rho).  In an x-uniform column it
    is the conservation law dw/dt + d(w^2/2 + e)/dz = ..., so a shock thinner
    than a cell keeps the model's jumps: a layer landing at Mach M is
    compressed about exp(M^2/2)-fold, not M^2-fold.  An enthalpy equation
    takes the place of the pressure equation, with a harmonic face density
    in the mass flux.  The face velocity is the one velocity, as in a
    staggered scheme (the model's 1D scheme in pyanalysis is one): it keeps
    its own history, and the cells take theirs from it by reconstruction.
    Against the resolved 1D state at 64 cells in z it has the centre probe's
    phase to 0.004 rad where the momentum form is 0.22 rad off, and the
    landing layer's density to 0.5% where the momentum form is 21% short
    (Gamma = 2; docs/pde.md).  Its advection is explicit: it takes a flow
    Courant limit maxCo of at most 1 (the acoustic limit is free).

    momentum: d(rho U)/dt + div(rho U U) = ..., pressure-based PIMPLE with
    the transonic pressure equation of rhoPimpleFoam, the default before
    the velocity form.  The transonic form carries the face density by an
    upwind-biased convection of P, which stays bounded through the scene's
    shocks (Mach numbers above 1, density ratios near 40) at flow and
    acoustic Courant numbers above 1.  Its captured shocks keep the momentum
    flux rho U U + P across them, not the model's jumps.

    In both, the density is advanced by continuity with the final mass flux,
    so that the total mass is conserved to round-off, and P follows from the
    closure.  The body force enters on the faces, balanced against the
    pressure (enthalpy) gradient, so that a resting stratified bed stays at
    rest (in the velocity form exactly: the hydrostatic bed has de/dz = -g).
    The time step keeps both the flow and the acoustic Courant numbers below
    maxCo and maxAcousticCo.

    Fields:
    \table
        Field  | Meaning                                   | Written
        rho    | density (number of grains per volume)     | yes
        U      | velocity, box frame                       | yes
        p      | granular pressure P(rho); file gives BCs  | yes
        phi    | mass flux through the faces               | yes
        phiv   | volume flux (velocity form only)          | yes
        e      | enthalpy of the closure (velocity form)   | yes
        rhoU   | mass-flux density, for period averages    | no
    \endtable

    Stops at once, naming the cell, the value and the time, if rho <= 0,
    b rho >= 1 or any value is not finite, and names a dying run before it
    reaches those: a speed an order of magnitude beyond the model's fastest
    (sound, plate and free fall together), or a time step cut below
    minDeltaTFraction (1e-6) of maxDeltaT to meet the Courant limits.

    Time schemes: any ddtScheme; with backward (second order) the previous
    time level is written with every time (rho_0, U_0, phi_0), so that a
    run continued from a written time takes the same steps as one that was
    never stopped.  A run continued from a written time starts from the
    exact time in <time>/uniform/time (setStartTime.H), not from the value
    of the folder's name, which has the controlDict's timePrecision digits.

\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "pimpleControl.H"
#include "vibratedBed.H"
#include "fluxReconstruction.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Hydrodynamic model of granular convection in a vibrated bed:"
        " compressible momentum, vibrated gravity, P = T rho/(1 - b rho)."
    );

    #include "postProcess.H"

    #include "addCheckCaseOptions.H"
    #include "setRootCaseLists.H"
    #include "createTime.H"
    #include "setStartTime.H"
    #include "createMesh.H"
    #include "createControl.H"
    #include "createFields.H"

    Info<< "\nStarting time loop\n" << endl;

    while (runTime.run())
    {
        #include "readCourantLimits.H"
        #include "acousticCourantNo.H"
        #include "setCourantDeltaT.H"

        ++runTime;

        Info<< "Time = " << runTime.timeName() << nl << endl;

        const dimensionedVector bodyForce(bed.bodyForce());

        // --- Pressure-velocity PIMPLE corrector loop
        while (pimple.loop())
        {
            if (pimple.firstIter())
            {
                #include "rhoEqn.H"
                bed.checkBounded(rho, U);
                #include "closure.H"
            }

            if (form == equationForm::velocity)
            {
                #include "UEqn.H"

                // --- Enthalpy corrector loop
                while (pimple.correct())
                {
                    #include "eEqn.H"
                    #include "rhoEqn.H"
                    bed.checkBounded(rho, U);
                    #include "closure.H"
                }
            }
            else
            {
                #include "rhoUEqn.H"

                // --- Pressure corrector loop
                while (pimple.correct())
                {
                    #include "pEqn.H"
                    #include "rhoEqn.H"
                    bed.checkBounded(rho, U);
                    #include "closure.H"
                }
            }
        }

        rhoU = rho*U;

        runTime.write();

        runTime.printExecutionTime(Info);
    }

    Info<< "End\n" << endl;

    return 0;
}


// ************************************************************************* //
