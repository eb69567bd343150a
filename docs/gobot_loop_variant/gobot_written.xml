<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="GobotVariant">
  <BehaviorTree ID="GobotVariant">
    <Fallback>
      <Sequence>
        <InfantRobotDistance_DirectSocialInteraction name="(infant-robot-distance direct-social-interaction)" />
        <Sounds name="(sounds)" />
      </Sequence>
      <Sequence>
        <Fallback>
          <InfantActivity_MovingToward name="(infant-activity moving-toward)" />
          <InfantRobotDistance_SocialInteraction name="(infant-robot-distance social-interaction)" />
        </Fallback>
        <Follow name="(follow)" />
      </Sequence>
      <FollowSounds name="(follow-sounds)" />
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Follow" />
    <Action ID="FollowSounds" />
    <Condition ID="InfantActivity_MovingToward" />
    <Condition ID="InfantRobotDistance_DirectSocialInteraction" />
    <Condition ID="InfantRobotDistance_SocialInteraction" />
    <Action ID="Sounds" />
  </TreeNodesModel>
</root>
