#include "fluxReconstruction.H"
#include "fvcSurfaceIntegrate.H"
#include "extrapolatedCalculatedFvPatchFields.H"

// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::fluxReconstruction::fluxReconstruction(const fvMesh& mesh)
:
    mesh_(mesh),
    SfHat_("SfHat", mesh.Sf()/mesh.magSf()),
    inverseMoment_("inverseMoment", inv(fvc::surfaceSum(SfHat_*mesh.Sf())))
{
    if (mesh.moving() || mesh.topoChanging())
    {
        FatalErrorInFunction
            << "fluxReconstruction keeps the mesh geometry of the first step;"
            << " the mesh must not move" << exit(FatalError);
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::tmp<Foam::volVectorField> Foam::fluxReconstruction::operator()
(
    const surfaceScalarField& flux
) const
{
    tmp<volVectorField> tv
    (
        new volVectorField
        (
            IOobject
            (
                "volIntegrate(" + flux.name() + ')',
                flux.instance(),
                mesh_,
                IOobject::NO_READ,
                IOobject::NO_WRITE
            ),
            inverseMoment_ & fvc::surfaceSum(SfHat_*flux),
            extrapolatedCalculatedFvPatchField<vector>::typeName
        )
    );

    tv.ref().correctBoundaryConditions();

    return tv;
}


Foam::tmp<Foam::volVectorField> Foam::fluxReconstruction::operator()
(
    const tmp<surfaceScalarField>& tflux
) const
{
    tmp<volVectorField> tv(operator()(tflux()));
    tflux.clear();
    return tv;
}


// ************************************************************************* //
