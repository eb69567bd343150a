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
        <Fallback>
          <InfantActivity_Stationary name="(infant-activity stationary)" />
          <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        </Fallback>
        <KeepAway name="(keep-away)" />
      </Sequence>
      <Sequence>
        <InfantActivity_MovingToward name="(infant-activity moving-toward)" />
        <FollowSounds name="(follow-sounds)" />
      </Sequence>
      <Sequence>
        <InfantRobotDistance_SolitaryPlay name="(infant-robot-distance solitary-play)" />
        <Follow name="(follow)" />
      </Sequence>
      <Sounds name="(sounds)" />
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Follow" />
    <Action ID="FollowSounds" />
    <Condition ID="InfantActivity_MovingAway" />
    <Condition ID="InfantActivity_MovingToward" />
    <Condition ID="InfantActivity_Stationary" />
    <Condition ID="InfantRobotDistance_DirectSocialInteraction" />
    <Condition ID="InfantRobotDistance_SolitaryPlay" />
    <Action ID="KeepAway" />
    <Action ID="Lights" />
    <Action ID="Sounds" />
  </TreeNodesModel>
</root>
