const bool adjustTimeStep =
    runTime.controlDict().getOrDefault("adjustTimeStep", false);
const scalar maxCo =
    runTime.controlDict().getOrDefault<scalar>("maxCo", 1);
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
