<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS profile of epc_loop (epc_ros/nodes/intra.py): the DDS endpoints of one process
     never match each other; LocalDelivery carries those messages inside the process. -->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <participant profile_name="epc_ros_intra_process" is_default_profile="true">
      <rtps>
        <propertiesPolicy>
          <properties>
            <property>
              <name>fastdds.ignore_local_endpoints</name>
              <value>true</value>
            </property>
          </properties>
        </propertiesPolicy>
      </rtps>
    </participant>
  </profiles>
</dds>
