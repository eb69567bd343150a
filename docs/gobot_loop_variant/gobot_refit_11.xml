<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="GobotVariant">
  <BehaviorTree ID="GobotVariant">
    <Fallback>
      <Sequence>
        <InfantActivity_MovingAway name="(infant-activity moving-away)" />
        <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        <Lights name="(lights)" />
      </Sequence>
      <Sequence>
        <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        <Sounds name="(sounds)" />
      </Sequence>
      <Sequence>
        <InfantActivity_Stationary name="(infant-activity stationary)" />
        <InfantRobotDistance_SolitaryPlay name="(infant-robot-distance solitary-play)" />
        <FollowSounds name="(follow-sounds)" />
      </Sequence>
      <Follow name="(follow)" />
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Follow" />
    <Action ID="FollowSounds" />
    <Condition ID="InfantActivity_MovingAway" />
    <Condition ID="InfantActivity_Stationary" />
    <Condition ID="InfantRobotDistance_DirectSocialInteraction" />
    <Condition ID="InfantRobotDistance_SolitaryPlay" />
    <Action ID="Lights" />
    <Action ID="Sounds" />
  </TreeNodesModel>
</root>
