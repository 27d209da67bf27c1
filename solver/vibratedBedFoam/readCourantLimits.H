const bool adjustTimeStep =
    runTime.controlDict().getOrDefault("adjustTimeStep", false);
const scalar maxCo =
    runTime.controlDict().getOrDefault<scalar>("maxCo", 1);
// The velocity form's advection is explicit: bounded at maxCo 2 in the
// extreme of pyanalysis.experiments.extremes, a cell emptied at 4
if (form == equationForm::velocity && maxCo > 1)
{
    FatalErrorInFunction
        << "maxCo " << maxCo << " is out of range: equationForm velocity"
        << " takes 0 < maxCo <= 1 (its advection is explicit)"
        << exit(FatalError);
}
const scalar maxAcousticCo =
    runTime.controlDict().getOrDefault<scalar>("maxAcousticCo", GREAT);
const scalar maxDeltaT =
    runTime.controlDict().getOrDefault<scalar>("maxDeltaT", GREAT);
// A healthy run never needs a step this far below its largest one
const scalar minDeltaTFraction =
    runTime.controlDict().getOrDefault<scalar>("minDeltaTFraction", 1e-6);
// Written times that the step lands on (whole periods, for the averages)
const bool landOnWrites =
    runTime.controlDict().get<word>("writeControl") == "adjustableRunTime";
const scalar writeInterval =
    runTime.controlDict().get<scalar>("writeInterval");
