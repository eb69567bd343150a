<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="Gobot">
  <BehaviorTree ID="Gobot">
    <Fallback>
      <Sequence>
        <InfantActivity_MovingAway name="(infant-activity moving-away)" />
        <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        <Lights name="(lights)" />
      </Sequence>
      <Sequence>
        <InfantActivity_MovingToward name="(infant-activity moving-toward)" />
        <InfantRobotDistance_SolitaryPlay name="(infant-robot-distance solitary-play)" />
        <BubblesLightsSounds name="(bubbles-lights-sounds)" />
      </Sequence>
      <Sequence>
        <InfantRobotDistance_SolitaryPlay name="(infant-robot-distance solitary-play)" />
        <Follow name="(follow)" />
      </Sequence>
      <Sequence>
        <InfantActivity_MovingAway name="(infant-activity moving-away)" />
        <FollowSounds name="(follow-sounds)" />
      </Sequence>
      <Bubbles name="(bubbles)" />
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Bubbles" />
    <Action ID="BubblesLightsSounds" />
    <Action ID="Follow" />
    <Action ID="FollowSounds" />
    <Condition ID="InfantActivity_MovingAway" />
    <Condition ID="InfantActivity_MovingToward" />
    <Condition ID="InfantRobotDistance_DirectSocialInteraction" />
    <Condition ID="InfantRobotDistance_SolitaryPlay" />
    <Action ID="Lights" />
  </TreeNodesModel>
</root>
