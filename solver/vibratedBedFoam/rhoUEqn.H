// The momentum form (equationForm momentum): rho U conserved, as in
// rhoPimpleFoam, with the paper's viscous force per unit mass times rho.
// Its captured shocks keep the momentum flux rho U U + P, which are not the
// model's jumps where the viscous shock is thinner than a cell.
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
