<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4" main_tree_to_execute="AbaTrial">
  <BehaviorTree ID="AbaTrial">
    <Fallback>
      <Sequence>
        <Inverter>
          <Response_Incorrect name="(response incorrect)" />
        </Inverter>
        <Inverter>
          <Response_Silent name="(response silent)" />
        </Inverter>
        <Fallback>
          <Last_Sd name="(last sd)" />
          <Prompted_Happy name="(prompted happy)" />
          <Prompted_Surprised name="(prompted surprised)" />
          <Prompted_Tired name="(prompted tired)" />
          <Prompted_Sad name="(prompted sad)" />
          <Prompted_Scared name="(prompted scared)" />
          <Prompted_Angry name="(prompted angry)" />
        </Fallback>
        <Praise name="(praise)" />
      </Sequence>
      <Sequence>
        <Target_Surprised name="(target surprised)" />
        <Inverter>
          <Prompts_K3 name="(prompts k3)" />
        </Inverter>
        <Fallback>
          <Last_Sd name="(last sd)" />
          <Prompted_Happy name="(prompted happy)" />
          <Prompted_Surprised name="(prompted surprised)" />
          <Prompted_Tired name="(prompted tired)" />
          <Prompted_Sad name="(prompted sad)" />
          <Prompted_Scared name="(prompted scared)" />
          <Prompted_Angry name="(prompted angry)" />
        </Fallback>
        <Prompt_Surprised name="(prompt surprised)" />
      </Sequence>
      <Sequence>
        <Target_Tired name="(target tired)" />
        <Inverter>
          <Prompts_K3 name="(prompts k3)" />
        </Inverter>
        <Fallback>
          <Last_Sd name="(last sd)" />
          <Prompted_Happy name="(prompted happy)" />
          <Prompted_Surprised name="(prompted surprised)" />
          <Prompted_Tired name="(prompted tired)" />
          <Prompted_Sad name="(prompted sad)" />
          <Prompted_Scared name="(prompted scared)" />
          <Prompted_Angry name="(prompted angry)" />
        </Fallback>
        <Prompt_Tired name="(prompt tired)" />
      </Sequence>
      <Sequence>
        <Target_Sad name="(target sad)" />
        <Inverter>
          <Prompts_K3 name="(prompts k3)" />
        </Inverter>
        <Fallback>
          <Last_Sd name="(last sd)" />
          <Prompted_Happy name="(prompted happy)" />
          <Prompted_Surprised name="(prompted surprised)" />
          <Prompted_Tired name="(prompted tired)" />
          <Prompted_Sad name="(prompted sad)" />
          <Prompted_Scared name="(prompted scared)" />
          <Prompted_Angry name="(prompted angry)" />
        </Fallback>
        <Prompt_Sad name="(prompt sad)" />
      </Sequence>
      <Sequence>
        <Target_Scared name="(target scared)" />
        <Inverter>
          <Prompts_K3 name="(prompts k3)" />
        </Inverter>
        <Fallback>
          <Last_Sd name="(last sd)" />
          <Prompted_Happy name="(prompted happy)" />
          <Prompted_Surprised name="(prompted surprised)" />
          <Prompted_Tired name="(prompted tired)" />
          <Prompted_Sad name="(prompted sad)" />
          <Prompted_Scared name="(prompted scared)" />
          <Prompted_Angry name="(prompted angry)" />
        </Fallback>
        <Prompt_Scared name="(prompt scared)" />
      </Sequence>
      <Sequence>
        <Target_Angry name="(target angry)" />
        <Inverter>
          <Prompts_K3 name="(prompts k3)" />
        </Inverter>
        <Fallback>
          <Last_Sd name="(last sd)" />
          <Prompted_Happy name="(prompted happy)" />
          <Prompted_Surprised name="(prompted surprised)" />
          <Prompted_Tired name="(prompted tired)" />
          <Prompted_Sad name="(prompted sad)" />
          <Prompted_Scared name="(prompted scared)" />
          <Prompted_Angry name="(prompted angry)" />
        </Fallback>
        <Prompt_Angry name="(prompt angry)" />
      </Sequence>
      <Sequence>
        <Inverter>
          <Prompts_K3 name="(prompts k3)" />
        </Inverter>
        <Fallback>
          <Last_Sd name="(last sd)" />
          <Prompted_Happy name="(prompted happy)" />
          <Prompted_Surprised name="(prompted surprised)" />
          <Prompted_Tired name="(prompted tired)" />
          <Prompted_Sad name="(prompted sad)" />
          <Prompted_Scared name="(prompted scared)" />
          <Prompted_Angry name="(prompted angry)" />
        </Fallback>
        <Prompt_Happy name="(prompt happy)" />
      </Sequence>
      <Trial_T9 name="(trial t9)" />
      <Sd name="(sd)" />
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Condition ID="Last_Sd" />
    <Action ID="Praise" />
    <Action ID="Prompt_Angry" />
    <Action ID="Prompt_Happy" />
    <Action ID="Prompt_Sad" />
    <Action ID="Prompt_Scared" />
    <Action ID="Prompt_Surprised" />
    <Action ID="Prompt_Tired" />
    <Condition ID="Prompted_Angry" />
    <Condition ID="Prompted_Happy" />
    <Condition ID="Prompted_Sad" />
    <Condition ID="Prompted_Scared" />
    <Condition ID="Prompted_Surprised" />
    <Condition ID="Prompted_Tired" />
    <Condition ID="Prompts_K3" />
    <Condition ID="Response_Incorrect" />
    <Condition ID="Response_Silent" />
    <Action ID="Sd" />
    <Condition ID="Target_Angry" />
    <Condition ID="Target_Sad" />
    <Condition ID="Target_Scared" />
    <Condition ID="Target_Surprised" />
    <Condition ID="Target_Tired" />
    <Condition ID="Trial_T9" />
  </TreeNodesModel>
</root>
