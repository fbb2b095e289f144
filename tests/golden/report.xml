<?xml version="1.0" encoding="UTF-8"?>
<testsuites name="locomo validate" tests="2" failures="1">
  <testsuite name="set.yaml" tests="2" failures="1" errors="0">
    <testcase classname="set.yaml" name="R001 6:12">
      <failure type="R001" message="clip 'idel' is not defined under clips:; add it there with its duration">set.yaml:6:12: error R001 clip 'idel' is not defined under clips:; add it there with its duration</failure>
    </testcase>
    <testcase classname="set.yaml" name="C003 21:5">
      <system-out>set.yaml:21:5: warning C003 'walk' has no stop entered on the right foot; add one so stops need no wait for the other foot</system-out>
    </testcase>
  </testsuite>
</testsuites>
