// Momentum per unit volume: the paper's viscous force per unit mass, times rho
tmp<fvVectorMatrix> tUEqn
(
    fvm::ddt(rho, U) + fvm::div(phi, U)
  - rho()*bed.viscousForce(U)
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
            fvc::interpolate(rho)*(bodyForce & mesh.Sf())
          - fvc::snGrad(p)*mesh.magSf()
        )
    );
}
