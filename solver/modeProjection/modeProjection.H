/*---------------------------------------------------------------------------*\
Class
    Foam::functionObjects::modeProjection

Group
    grpFieldFunctionObjects

Description
    Projections of fields on the horizontal Fourier modes of the box, at
    every step: for m = 1 ... modes and k = m pi/L across the box width L,

        c_m(f) = (1/V) integral f cos(k (x - x0)) dV,
        s_m(f) = (1/V) integral f sin(k (x - x0)) dV,

    with x0 the box's left wall.  A seeded perturbation's growth is the
    growth of its own mode's projection, which a line of probes samples
    only at a few points and with their noise.  On a box with slip or
    no-slip sides, c_m of rho is mode m of the density (cos m pi x/L);
    with periodic sides only even m fit the box, and the mode's amplitude
    is the modulus of (c_m, s_m).  Vector fields are projected component
    by component.  The weights are built once from the cell centres and
    volumes, so a moving or otherwise dynamic mesh is refused.  In parallel
    every rank sums its cells and the master alone writes.

Usage
    Example of function object specification:
    \verbatim
    modeProjection
    {
        type            modeProjection;
        libs            (modeProjection);
        fields          (rho U);
        modes           4;
        writeControl    timeStep;
        writeInterval   1;
    }
    \endverbatim

    Where the entries comprise:
    \table
        Property     | Description                          | Required | Default value
        type         | type name: modeProjection            | yes      |
        libs         | the library: (modeProjection)        | yes      |
        fields       | scalar and vector fields to project  | yes      |
        modes        | highest mode number m, at least 1    | yes      |
        writeControl | when to write (timeStep: every step) | no       | timeStep
        writeInterval | steps between writes                | no       | 1
        writePrecision | digits of the values written       | no       | the run's
    \endtable

    Output data is written to the file
    postProcessing/\<name\>/\<startTime\>/modeProjection.dat: the time,
    then c_m and s_m of each field (component) for m = 1 ... modes.

See also
    Foam::functionObjects::fvMeshFunctionObject
    Foam::functionObjects::writeFile

SourceFiles
    modeProjection.C

\*---------------------------------------------------------------------------*/

#ifndef functionObjects_modeProjection_H
#define functionObjects_modeProjection_H

#include "fvMeshFunctionObject.H"
#include "writeFile.H"
#include "volFieldsFwd.H"
#include "DynamicList.H"

namespace Foam
{
namespace functionObjects
{

class modeProjection
:
    public fvMeshFunctionObject,
    public writeFile
{
    // Private data

        //- Fields to project
        wordList fieldNames_;

        //- Highest mode number
        label modes_;

        //- cos and sin of m k1 (x - x0) times the cell volume over the
        //  box's volume, mode by mode
        List<scalarField> cosWeights_;
        List<scalarField> sinWeights_;


    // Private Member Functions

        //- Build the weights from the mesh
        void calcWeights();

        //- The column names of the file
        void writeFileHeader(Ostream& os);

        //- Append the projections of one component to a row (collective)
        void project(const scalarField& values, DynamicList<scalar>& row) const;


public:

    //- Runtime type information
    TypeName("modeProjection");


    // Constructors

        //- Construct from Time and dictionary
        modeProjection
        (
            const word& name,
            const Time& runTime,
            const dictionary& dict
        );

        //- No copy construct
        modeProjection(const modeProjection&) = delete;

        //- No copy assignment
        void operator=(const modeProjection&) = delete;


    //- Destructor
    virtual ~modeProjection() = default;


    // Member Functions

        //- Read the settings
        virtual bool read(const dictionary& dict);

        //- Nothing to do before writing
        virtual bool execute();

        //- Write a row of projections
        virtual bool write();
};


} // End namespace functionObjects
} // End namespace Foam

#endif

// ************************************************************************* //
