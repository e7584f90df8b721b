<?xml version='1.0' encoding='utf-8'?>
<BEHAVIORS format="repertoire.diagram/1" software="robot-repertoire 0.1.0" command="tests/data/make_malformed.py">
  <BEHAVIOR name="door" type="sequence">
    <VARIABLES />
    <PRECOND>stand-still</PRECOND>
    <EFFECT>force-following</EFFECT>
    <META>{"labels": ["stand-still", "force-following"], "svm": "linear"}</META>
    <SEQUENCE>
      <BEHAVIOR name="stand-still" index="0" start="0.0" end="0.5">
        <CONDITION name="duration" value="0.5" />
        <CONDITION name="goal" value="0.0" />
      </BEHAVIOR>
      <BEHAVIOR name="force-following" index="1" start="0.5" end="2.0">
        <CONDITION name="duration" value="1.5" />
        <CONDITION name="duration" value="inf" />
      </BEHAVIOR>
    </SEQUENCE>
  </BEHAVIOR>
</BEHAVIORS>
