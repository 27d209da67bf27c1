// Keep both Courant numbers under their limits; cut the step at once, grow
// it gently (as OpenFOAM's setDeltaT.H does for the flow Courant number).
if (adjustTimeStep)
{
    const scalar maxDeltaTFact = min
    (
        maxCo/(CoNum + SMALL),
        maxAcousticCo/(acousticCoNum + SMALL)
    );
    const scalar deltaTFact =
        min(min(maxDeltaTFact, 1.0 + 0.1*maxDeltaTFact), 1.2);

    scalar deltaT = min(deltaTFact*runTime.deltaTValue(), maxDeltaT);

    // Land on the next write time in whole steps, none longer than the
    // Courant limits allow: Time::adjustDeltaT rounds the count of steps to
    // the nearest, which can stretch a step by up to a half.  Write times
    // count from the exact start (setStartTime.H), not from the rounded
    // value of its folder's name that runTime.startTime() holds.
    if (landOnWrites)
    {
        const scalar sinceStart = runTime.value() - startTimeValue;
        const scalar toNextWrite =
            writeInterval*(std::floor(sinceStart/writeInterval + 1e-9) + 1)
          - sinceStart;
        deltaT = toNextWrite/std::ceil(toNextWrite/deltaT - 1e-9);
    }
    runTime.setDeltaT(deltaT, !landOnWrites);

    Info<< "deltaT = " << runTime.deltaTValue() << endl;

    // A step cut by orders of magnitude to meet the Courant limits belongs to
    // a dying run (a cell emptying, a velocity running away): without this
    // stop it creeps on towards deltaT ~ 1e-307 and a floating-point trap.
    if (runTime.deltaTValue() < minDeltaTFraction*maxDeltaT)
    {
        bed.stopDyingRun
        (
            rho,
            U,
            "the time step has collapsed to "
          + Foam::name(runTime.deltaTValue()) + ", below "
          + Foam::name(minDeltaTFraction) + " of maxDeltaT = "
          + Foam::name(maxDeltaT) + ": the Courant numbers (flow "
          + Foam::name(CoNum) + ", acoustic " + Foam::name(acousticCoNum)
          + ") cannot be kept under maxCo = " + Foam::name(maxCo)
          + " and maxAcousticCo = " + Foam::name(maxAcousticCo)
        );
    }
}
