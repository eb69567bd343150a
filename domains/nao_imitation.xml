<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="NaoImitation">
  <BehaviorTree ID="NaoImitation">
    <Fallback>
      <Phase_Over name="(phase over)" />
      <Sequence>
        <Phase_Intro name="(phase intro)" />
        <MirrorIntro name="(mirror-intro)" />
      </Sequence>
      <Sequence>
        <Step_Prompted name="(step prompted)" />
        <Wait name="(wait)" />
      </Sequence>
      <Sequence>
        <Step_Graded name="(step graded)" />
        <Band_Correct name="(band correct)" />
        <Praise name="(praise)" />
      </Sequence>
      <Sequence>
        <Step_Graded name="(step graded)" />
        <Feedback name="(feedback)" />
      </Sequence>
      <Sequence>
        <Phase_Trial2a name="(phase trial2a)" />
        <Inverter>
          <FirstCorrect name="(first-correct)" />
        </Inverter>
        <MirrorAndPrompt name="(mirror-and-prompt)" />
      </Sequence>
      <Sequence>
        <Phase_Trial2b name="(phase trial2b)" />
        <MoreTime name="(more-time)" />
      </Sequence>
      <Demonstrate name="(demonstrate)" />
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Condition ID="Band_Correct" />
    <Action ID="Demonstrate" />
    <Action ID="Feedback" />
    <Condition ID="FirstCorrect" />
    <Action ID="MirrorAndPrompt" />
    <Action ID="MirrorIntro" />
    <Action ID="MoreTime" />
    <Condition ID="Phase_Intro" />
    <Condition ID="Phase_Over" />
    <Condition ID="Phase_Trial2a" />
    <Condition ID="Phase_Trial2b" />
    <Action ID="Praise" />
    <Condition ID="Step_Graded" />
    <Condition ID="Step_Prompted" />
    <Action ID="Wait" />
  </TreeNodesModel>
</root>
