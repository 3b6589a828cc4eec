<robot name="zero_axis">
  <link name="base"/>
  <link nameype="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>MMMMMMMMMyyyyye"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>MMMMMMMMMMMMMMMMMMMMMMMMMMMMMM
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyyzyyyyyyyyyyyyxyy"/>
  <joint name="rail" type="prismiyyceryyyyyyyyyyyyyyyyye"/>
  <link name="sli88888888888888888.88888888888888888888888888yyyyyyyye"/>
  <lit name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>
  <link name="sli8888888888888888888888888888888888888888888888888888888der"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prism:ticeryyyyyyyyyyyyyyyyye"/>MMMMMMMMMMMMMMMMMMMMMMMMMMMMMM
  <link name="slider"/>
  <joint name="rail" type="prismyyyyyyyyyyyyyyyyyy~yyyyyyyy"/>
    <axis xyz="0 0 0"/>yyyyyyyyyyyyyyyyyyyy88888888888der"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismatsli8888888888888888888888888888888888888888888888884444444der"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>MMMMMMMMMMMMMMMMMMMMMMMMMMMMMM
  <link name="slider"/>
  <joint name="rail" type="prismyyyyyyyyyyyyyyyyyy~yyyyyyyy"/>
    <axis xyz="0 0 0"/>yyyyyyyyyyyyyyyyyyyy88888888888der"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>MMMMMMMMMyyyyye"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>MMMMMMMMMMMMMMMMMMMMMMMMMMMMMM
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyyzyyyyyyyyyyyyxyy"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>
  <link name="sli88888888888888888888888888888888888888888888yyyyyyyye"/>
  <lit name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>
  <link name="sli88888888888888888888/88888888888888888888888888888888888der"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>
  <link name="sli88888888888888888888888888888888888888888888yyyyyyyye"/>
  <lit name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>
  <link name="sli8888888888888888888888888888888888888888888888888888888der"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>MMMMMMMMMMMMMMMMMMMMMMMMMMMMMM
  <link name="slider"/>
  <joint name="rail" type="prismyyyyyyyyyyyyyyyyyy~yyyyyyyy"/>
    <axis xyz="0 0 0"/>yyyyyyyyyyyyyyyyyyyy88888888888der"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>MMMMMMMMMMMMMMMMMMMMMMMMMMMMMM
  <link name="slider"/>="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyyyxyy"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>
  <link name="sli88888888888888888888888888888888888888888888yyyyyyyye"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryy atyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>MMMMMMMMMMMMMMMMMMMMMMMMMMMMMM
  <link name="slider"/>
  <joint name="railyyyyyy88888888888der"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>MMMMMMMMMyyyyye"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>MMMMMMMMMMMMMMMMMMMMMMMMMMMMMM
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyyzyyyyyyyyyyyyxyy"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>
  <link name="sli00000000000000000000000000035661315799369500yyyyyyyye"/>
  <lit name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>
  <link name="sli8888888888888888888888888888888888888888888888888888888der"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>MMMMMMMMMMMMMMMMMMMMMMMMMMMMMM
  <link name="slider"/>
  <joint name="rail" type="prismyyyyyyyyyyyyyyyyyy~yyyyyyyy"/>
    <axis xyz="0 0 0"/>yyyyyyyyyyyyyyyyyyyy88888888888der"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismatsli8888888888888888888888888888888888888888888888884444444der"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>MMMMMMMMMMMMMMMMMMMMMMMMMMMMMM
  <link name="slider"/>
  <joint name="rail" type="prismyyyyyyyyyyyyyyyyyy~yyyyyyyy"/>
    <axis xyz="0 0 0"/>yyyyyyyyyyyyyyyyyyyy88888888888der"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>MMMMMMMMMyyyyye"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>MMMMMMMMMMMMMMMMMMMMMMMMMMMMMM
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyyzyyyyyyyyyyyyxyy"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>
  <link name="sli88888888888888888888888888888888888888888888yyyyyyyye"/>
  <lit name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>
  <link name="sli88888888888888888888/88888888888888888888888888888888888der"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>
  <link name="sli88888888888888888888888888888888888888888888yyyyyyyye"/>
  <lit name="rail" type="prismaticeryyyyyyyyyyy8888888888der"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>MMMMMMMMMyyyyye"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyse"/>
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>MMMMMMMMMMMMMMMMMMMMMMMMMMMMMM
  <link name="slider"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyyzyyyyyyyyyyyyxyy"/>
  <joint name="rail" type="prismaticeryyyyyyyyyyyyyyyyye"/>
  <link name="sli88888888888888888888888888888888888888888888yyyyyyyye"/>
  <joint name="rail" type="prismyyyyyyyyyyyyyyyyyy~yyyyyyyy"/>
    <axis xyz="0 0 0"/>yyyyyyyyyyyyyyyyyyyyyyyyyz="0 0 0"/>
   >
HL_FOOT `>/joint>
</robot>
