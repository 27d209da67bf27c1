// The velocity equation per unit mass, as the paper writes it, with the
// advection in Lamb's form (U.grad)U = grad(K) - U x curl(U), K = |U|^2/2.
// In an x-uniform column the curl vanishes and the equation is the
// conservation law d(w)/dt + d(K + e)/dz = ...: K and, in eEqn.H, the
// enthalpy e enter as face values, so a captured shock keeps the model's
// jump in K + e.  The advection is explicit, iterated by the outer
// correctors; its face K is interpolate(K) (central: fvSchemes says why).
if (pimple.firstIter())
{
    twoOldLevels = ddtUScheme == "backward" && U.nOldTimes() >= 2;
}

K = 0.5*magSqr(U);
K.correctBoundaryConditions();
Uadvected = U;
Uadvected.correctBoundaryConditions();

tmp<fvVectorMatrix> tUEqn
(
    fvm::ddt(U) - bed.viscousForce(U)
 ==
  - fvc::surfaceIntegrate
    (
        mesh.Sf()*fvc::interpolate(K, "interpolate(K)")
    )
  + (U ^ fvc::curl(Uadvected))
);
fvVectorMatrix& UEqn = tUEqn.ref();

if (pimple.momentumPredictor())
{
    solve
    (
        UEqn
     ==
        reconstruct
        (
            (bodyForce & mesh.Sf())
          - fvc::snGrad(e)*mesh.magSf()
        )
    );
}
