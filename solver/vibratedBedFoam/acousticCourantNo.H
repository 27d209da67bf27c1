// Flow Courant number, and the acoustic one of the fastest wave |U| + c
scalar CoNum = 0;
scalar acousticCoNum = 0;
{
    const scalarField sumPhi
    (
        fvc::surfaceSum(mag(phi))().primitiveField()/rho.primitiveField()
    );
    const scalarField sumSound
    (
        fvc::surfaceSum(fvc::interpolate(bed.c(rho))*mesh.magSf())()
       .primitiveField()
    );
    const scalarField& V = mesh.V().field();

    CoNum = 0.5*gMax(sumPhi/V)*runTime.deltaTValue();
    acousticCoNum = 0.5*gMax((sumPhi + sumSound)/V)*runTime.deltaTValue();
}
Info<< "Courant Number max: " << CoNum
    << " acoustic: " << acousticCoNum << endl;
