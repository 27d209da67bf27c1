// The exact start time of a restart.  Time folders have short names
// (controlDict: timeFormat fixed, timePrecision 6), and v1912 starts from the
// value of the folder's name, rounded to those digits; the exact value is in
// <time>/uniform/time, written with every time at full precision.  Taking it
// makes a restarted run take the same steps as the uninterrupted one.
scalar startTimeValue = runTime.value();
{
    IOdictionary timeDict
    (
        IOobject
        (
            "time",
            runTime.timeName(),
            "uniform",
            runTime,
            IOobject::READ_IF_PRESENT,
            IOobject::NO_WRITE,
            false
        )
    );
    scalar exact = startTimeValue;
    if
    (
        timeDict.readIfPresent("value", exact)
     && exact != startTimeValue
     && Time::timeName(exact) == runTime.timeName()
    )
    {
        std::ostringstream digits;
        digits.precision(17);
        digits << exact;
        Info<< "Starting from the exact time " << digits.str().c_str()
            << " of " << runTime.timeName() << "/uniform/time" << nl << endl;
        runTime.setTime(exact, runTime.timeIndex());
        startTimeValue = exact;
    }
}
