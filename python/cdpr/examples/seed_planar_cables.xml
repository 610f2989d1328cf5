<?xml version="1.0" encoding="utf-8"?>
<cables default_cable_set="main">
  <cable_set id="main">
    <cable_ideal name="cable 1" attachment_reference="joint">
      <properties>
        <force_min>0.05</force_min>
        <force_max>13.0</force_max>
      </properties>
      <attachments>
        <attachment>
          <link>0</link>
          <location>-0.283 0.6 0.0</location>
        </attachment>
        <attachment>
          <link>1</link>
          <location>-0.04 0.03 0.0</location>
        </attachment>
      </attachments>
    </cable_ideal>
    <cable_ideal name="cable 2" attachment_reference="joint">
      <properties>
        <force_min>0.05</force_min>
        <force_max>13.0</force_max>
      </properties>
      <attachments>
        <attachment>
          <link>0</link>
          <location>0.283 0.6 0.0</location>
        </attachment>
        <attachment>
          <link>1</link>
          <location>0.04 0.03 0.0</location>
        </attachment>
      </attachments>
    </cable_ideal>
  </cable_set>
</cables>
