/*---------------------------------------------------------------------------*\
    modeProjection: projections of fields on the horizontal modes of the box
\*---------------------------------------------------------------------------*/

#include "modeProjection.H"
#include "volFields.H"
#include "mathematicalConstants.H"
#include "addToRunTimeSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace functionObjects
{
    defineTypeNameAndDebug(modeProjection, 0);
    addToRunTimeSelectionTable(functionObject, modeProjection, dictionary);
}
}


// * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * //

void Foam::functionObjects::modeProjection::calcWeights()
{
    const boundBox& box = mesh_.bounds();
    const scalar k1 = constant::mathematical::pi/box.span().x();
    const scalarField x(mesh_.C().primitiveField().component(vector::X));
    const scalarField share(mesh_.V().field()/gSum(mesh_.V().field()));

    cosWeights_.setSize(modes_);
    sinWeights_.setSize(modes_);
    for (label m = 1; m <= modes_; ++m)
    {
        const scalarField phase(m*k1*(x - box.min().x()));
        cosWeights_[m - 1] = share*cos(phase);
        sinWeights_[m - 1] = share*sin(phase);
    }
}


void Foam::functionObjects::modeProjection::writeFileHeader(Ostream& os)
{
    writeHeader(os, "Projections on cos and sin of m pi (x - x0)/L");
    writeCommented(os, "Time");

    for (const word& fieldName : fieldNames_)
    {
        wordList components(1, fieldName);
        if (mesh_.foundObject<volVectorField>(fieldName))
        {
            components = wordList
            ({
                fieldName + "_x", fieldName + "_y", fieldName + "_z"
            });
        }
        for (const word& component : components)
        {
            for (label m = 1; m <= modes_; ++m)
            {
                writeTabbed(os, "cos" + Foam::name(m) + "(" + component + ")");
                writeTabbed(os, "sin" + Foam::name(m) + "(" + component + ")");
            }
        }
    }
    os  << endl;
}


void Foam::functionObjects::modeProjection::project
(
    const scalarField& values,
    DynamicList<scalar>& row
) const
{
    for (label m = 0; m < modes_; ++m)
    {
        row.append(gSum(cosWeights_[m]*values));
        row.append(gSum(sinWeights_[m]*values));
    }
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::functionObjects::modeProjection::modeProjection
(
    const word& name,
    const Time& runTime,
    const dictionary& dict
)
:
    fvMeshFunctionObject(name, runTime, dict),
    writeFile(mesh_, name, typeName, dict),
    modes_(0)
{
    read(dict);
}


// * * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * //

bool Foam::functionObjects::modeProjection::read(const dictionary& dict)
{
    fvMeshFunctionObject::read(dict);
    writeFile::read(dict);

    fieldNames_ = dict.get<wordList>("fields");
    modes_ = dict.get<label>("modes");
    if (modes_ < 1)
    {
        FatalIOErrorInFunction(dict)
            << "modes = " << modes_ << " is out of range: allowed modes >= 1"
            << exit(FatalIOError);
    }
    // The weights hold the cell centres and volumes of this one mesh
    if (mesh_.dynamic() || mesh_.moving())
    {
        FatalIOErrorInFunction(dict)
            << "mesh " << mesh_.name() << " is dynamic or moving: "
            << typeName << " needs a static mesh"
            << exit(FatalIOError);
    }
    calcWeights();

    return true;
}


bool Foam::functionObjects::modeProjection::execute()
{
    return true;
}


bool Foam::functionObjects::modeProjection::write()
{
    // Every rank sums its cells (gSum is collective); the master writes
    DynamicList<scalar> row;
    for (const word& fieldName : fieldNames_)
    {
        if (mesh_.foundObject<volScalarField>(fieldName))
        {
            project
            (
                mesh_.lookupObject<volScalarField>(fieldName).primitiveField(),
                row
            );
        }
        else if (mesh_.foundObject<volVectorField>(fieldName))
        {
            const vectorField& values =
                mesh_.lookupObject<volVectorField>(fieldName).primitiveField();
            for (direction d = 0; d < vector::nComponents; ++d)
            {
                project(values.component(d), row);
            }
        }
        else
        {
            FatalErrorInFunction
                << "no scalar or vector field " << fieldName << " to project"
                << exit(FatalError);
        }
    }

    if (Pstream::master())
    {
        if (!writtenHeader_)
        {
            writeFileHeader(file());
            writtenHeader_ = true;
        }
        writeCurrentTime(file());
        for (const scalar value : row)
        {
            file()<< token::TAB << value;
        }
        file()<< endl;
    }

    return true;
}


// ************************************************************************* //
